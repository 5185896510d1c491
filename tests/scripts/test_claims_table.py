"""scripts/claims_table.py: which condition a record counts for."""

import pytest


@pytest.mark.parametrize("name, preset, condition", [
    ("matrix-ppo-condition-planar-deg-seed-3", "planar_deg", "planar_deg"),
    ("matrix-ppo-condition-humanlike-no-planar-seed-0", "humanlike", "humanlike_no_planar"),  # not its preset
    ("matrix-ppo-condition-humanlike-seed-12", "humanlike", "humanlike"),
    ("ppo-humanlike-clock10-fast-s0", "humanlike", "humanlike"),  # not a sweep record: its preset
])
def test_a_sweep_record_counts_for_its_condition_and_any_other_for_its_preset(load_script, name, preset, condition):
    assert load_script("claims_table").condition_of(name, preset) == condition
