"""Checkpoints chosen on validation seeds (pipelines/selection.py)."""

from pathlib import Path

import pytest

from planargait.gait.report import GaitReport
from planargait.pipelines.selection import gait_along_training

RECORD = Path(__file__).resolve().parents[2] / "results/records/ppo-humanlike-pd28-fast-s2/evaluation/gait.json"


def test_gait_along_training_reads_the_speed_the_gate_measures_the_thigh_at_60_percent_and_the_torso():
    summary = GaitReport.load(RECORD)
    columns = gait_along_training(summary)
    legs = summary.legs.values()
    assert columns["speed_mps"] == pytest.approx(summary.speed_mps, abs=0.005)
    assert columns["worst_pv3_percent"] == pytest.approx(max(leg.pv[2] for leg in legs), abs=0.005)
    assert columns["worst_waveform_rms_deg"] == pytest.approx(
        max(value for leg in legs for value in leg.waveform_rms_deg.values()), abs=0.005)
    assert columns["thigh_at_60pct_deg"] == pytest.approx(
        sum(leg.waveform_deg["thigh"][60] for leg in legs) / 2, abs=0.005)
    assert (columns["torso_pitch_min_deg"], columns["torso_pitch_max_deg"]) == (
        pytest.approx(summary.torso_pitch_min_deg, abs=0.005), pytest.approx(summary.torso_pitch_max_deg, abs=0.005))


def test_a_checkpoint_without_cycles_leaves_the_gait_columns_empty():
    summary = GaitReport.load(RECORD)
    for leg in summary.legs.values():
        leg.waveform_deg = leg.waveform_rms_deg = leg.pv = None
    columns = gait_along_training(summary)
    assert (columns["worst_waveform_rms_deg"], columns["worst_pv3_percent"], columns["thigh_at_60pct_deg"]) == ("", "", "")
