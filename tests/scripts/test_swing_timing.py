"""scripts/swing_timing.py: where the thigh's extension ends, read from a record's gait report."""

import copy
import json
from pathlib import Path

import numpy as np

RECORD = Path(__file__).resolve().parents[2] / "results" / "records" / "ppo-humanlike-pd38-fast-s0"


def test_a_walker_row_reads_the_thigh_where_the_waveform_puts_it(load_script):
    script = load_script("swing_timing")
    data = json.loads((RECORD / "evaluation" / "gait.json").read_text())
    thigh = 20.0 * np.cos(2 * np.pi * (np.arange(101) - 30) / 100.0 + np.pi)  # lowest at 30 % of the cycle
    for leg in ("left", "right"):
        data["legs"][leg]["waveform_deg"]["thigh"] = thigh.tolist()
    row = script._row("synthetic", data)
    assert row["thigh_min_pct"] == 30 and row["thigh_min_deg"] == -20.0
    assert abs(row["thigh_at_60pct_deg"] - thigh[60]) < 1e-9
    assert row["hip_range_deg"] == (data["legs"]["left"]["hip_range_deg"] + data["legs"]["right"]["hip_range_deg"]) / 2


def test_only_walks_near_the_human_pace_on_the_held_out_seeds_count(load_script):
    script = load_script("swing_timing")
    data = json.loads((RECORD / "evaluation" / "gait.json").read_text())
    assert script._row("pd38 s0", data)["meets_every_target"]
    slow, validation = copy.deepcopy(data), copy.deepcopy(data)
    slow["speed_mps"] = 0.7
    validation["seeds"] = list(range(500, 520))
    assert script._row("slow", slow) is None and script._row("validation", validation) is None


def test_a_policy_recorded_twice_counts_once(load_script):
    script = load_script("swing_timing")
    names = [row["record"] for row in script.walkers(r"pd3[47]-fast-s2$")]
    assert names == ["ppo-humanlike-pd34-fast-s2"]
