import json

import numpy as np
import pytest

from planargait.errors import DegenerateDataError, InputError
from planargait.gait.recording import GaitRecording
from planargait.gait.report import gait_report
from planargait.gait.synthetic import synthetic_trajectory
from planargait.gait.trajectory import recording_from_trajectory

LEG_KEYS = {
    "pv", "u3", "u3t", "eps_mean", "cycles", "touchdowns", "liftoffs", "heel_strikes", "toe_offs",
    "flat_foot_strikes", "heel_strike_ratio", "toe_off_ratio", "flat_foot_ratio", "hs_spread_deg", "to_spread_deg",
}
TOP_KEYS = {"source", "steps", "duration_s", "fell", "speed_mps", "distance_m", "cadence_spm",
            "cost_of_transport", "legs", "symmetry"}


def test_known_answers_on_a_synthetic_gait():
    arrays = synthetic_trajectory(steps=1000, dt_s=0.0165, cycle_s=1.1, duty=0.6, speed_mps=1.2)
    report = gait_report(recording_from_trajectory(arrays))
    assert report.steps == 1000
    assert report.duration_s == pytest.approx(16.5)
    assert report.speed_mps == pytest.approx(1.2, rel=1e-3)
    assert report.cadence_spm == pytest.approx(2 * 60 / 1.1, rel=0.01)
    assert report.duty_factor == pytest.approx(0.6, abs=0.02)
    for leg in report.legs.values():
        assert leg.cycle_basis == "heel_strike"
        assert leg.pv[2] < 1e-6 and leg.eps_mean < 1e-9
        assert leg.heel_strike_ratio == 1.0 and leg.toe_off_ratio == 1.0 and leg.flat_foot_ratio == 0.0
        assert leg.cycles == leg.heel_strikes - 1
        assert leg.hs_spread_deg < 2.0  # every step lands the same way (to one sample)
        assert leg.step_length_m > 0
    assert report.symmetry.pv1_diff < 0.1
    assert report.symmetry.step_time_ratio == pytest.approx(1.0, abs=0.02)
    work = np.abs(arrays["torques"] * arrays["joint_speeds"]).sum() * 0.0165
    assert report.cost_of_transport == pytest.approx(work / (30.0 * 9.8 * report.distance_m), rel=1e-3)


def test_noise_raises_pv3_and_eps():
    report = gait_report(recording_from_trajectory(synthetic_trajectory(off_plane_deg=2.0)))
    assert 0.1 < report.legs["left"].pv[2] < 5
    assert report.legs["left"].eps_mean == pytest.approx(4.0, rel=0.2)


@pytest.mark.parametrize("strike, ratio_key", [("flat", "flat_foot_ratio"), ("toe", None)])
def test_no_heel_strikes_fall_back_to_touchdown_cycles(strike, ratio_key):
    report = gait_report(recording_from_trajectory(synthetic_trajectory(strike=strike)))
    left = report.legs["left"]
    assert left.cycle_basis == "touchdown" and left.heel_strikes == 0 and left.cycles > 5
    assert left.heel_strike_ratio == 0.0
    if ratio_key:
        assert getattr(left, ratio_key) == 1.0
    assert any("touchdown to touchdown" in note for note in report.notes)


def test_gait_json_shape_and_nulls(tmp_path):
    report = gait_report(recording_from_trajectory(synthetic_trajectory()))
    path = report.save(tmp_path / "gait.json")
    data = json.loads(path.read_text())
    assert TOP_KEYS <= set(data)
    assert set(data["legs"]) == {"left", "right"}
    for leg in data["legs"].values():
        assert LEG_KEYS <= set(leg)
        assert len(leg["pv"]) == 3 and len(leg["u3"]) == 3
    assert set(data["symmetry"]) == {"pv1_diff", "step_time_ratio", "step_length_ratio"}
    assert isinstance(data["fell"], bool) and isinstance(data["steps"], int)


def test_marker_data_gives_nulls_not_inventions():
    from planargait.gait.loading import load_recording
    from planargait.gait.reference import human_trial_path

    data = gait_report(load_recording(human_trial_path("walk1"))).to_dict()
    assert data["cost_of_transport"] is None
    for leg in data["legs"].values():
        for key in ("touchdowns", "liftoffs", "flat_foot_strikes", "heel_strike_ratio", "toe_off_ratio"):
            assert leg[key] is None
    json.dumps(data, allow_nan=False)


def _still_recording(steps=200):
    zeros = np.zeros((steps, 2), dtype=bool)
    return GaitRecording(
        source="still", kind="simulation", t_s=np.arange(steps) * 0.0165,
        elevation_deg=np.tile([0.0, 0.0, 90.0], (steps, 2, 1)), heel_strike=zeros, toe_off=zeros,
        touchdown=zeros, liftoff=zeros, contact=~zeros,
    )


def test_standing_still_and_no_cycles():
    with pytest.raises(DegenerateDataError, match="no complete gait cycle"):
        gait_report(_still_recording())
    with pytest.raises(DegenerateDataError, match="zero variance"):
        gait_report(_still_recording(), cycles="whole")
    with pytest.raises(InputError, match="unknown cycle basis"):
        gait_report(_still_recording(), cycles="stride")


def test_without_required_cycles_the_whole_record_is_used():
    arrays = synthetic_trajectory(steps=50)  # shorter than one stride
    report = gait_report(recording_from_trajectory(arrays), require_cycles=False)
    assert report.legs["left"].cycle_basis == "whole" and report.legs["left"].cycles == 0


def test_per_cycle_metrics_equal_the_lu_plane_and_pca():
    from planargait.gait.pca import pca
    from planargait.gait.plane import fit_plane
    from planargait.gait.report import cycle_spans

    arrays = synthetic_trajectory(off_plane_deg=3.0, seed=5)
    arrays["elevation"][100:104, 0, 1] = np.nan  # a gap inside one cycle
    recording = recording_from_trajectory(arrays)
    report = gait_report(recording)
    spans = cycle_spans(recording, 0, "heel_strike")
    for (start, end), cycle in zip(spans, report.legs["left"].per_cycle):
        chunk = recording.elevation_deg[start:end, 0]
        chunk = chunk[np.isfinite(chunk).all(axis=1)]
        assert cycle["samples"] == chunk.shape[0]
        assert cycle["eps_deg2"] == pytest.approx(fit_plane(chunk).eps, rel=1e-8)
        np.testing.assert_allclose(cycle["pv"], pca(chunk).pv, rtol=1e-8, atol=1e-9)


def test_a_saved_report_loads_back_the_same(tmp_path):
    from planargait.gait.report import GaitReport

    report = gait_report(recording_from_trajectory(synthetic_trajectory()))
    path = report.save(tmp_path / "gait.json")
    loaded = GaitReport.load(path)
    assert loaded.to_dict() == report.to_dict()
    assert loaded.legs["left"].pv == report.legs["left"].pv and loaded.symmetry == report.symmetry
    assert not {"episodes", "falls", "fall_rate", "spread"} & set(report.to_dict())  # aggregate-only keys


def test_an_aggregate_loads_with_its_spread_and_falls(tmp_path):
    from planargait.evaluate.aggregate import aggregate
    from planargait.gait.report import GaitReport

    reports = [gait_report(recording_from_trajectory(synthetic_trajectory(off_plane_deg=n, seed=k))).to_dict()
               for k, n in enumerate((0.0, 2.0, 4.0))]
    reports[1]["fell"] = True
    summary = aggregate(reports, source="three")
    summary["policy"] = {"source": "x"}  # an evaluation's extra keys are left out
    loaded = GaitReport.from_dict(summary)
    assert (loaded.episodes, loaded.falls, loaded.fall_rate) == (3, 1, pytest.approx(1 / 3))
    assert loaded.spread.legs["left"].pv[2] == pytest.approx(summary["spread"]["legs"]["left"]["pv"][2])
    assert loaded.legs["right"].heel_strike_ratio == summary["legs"]["right"]["heel_strike_ratio"]


@pytest.mark.parametrize("text, problem", [("{", "not valid JSON"), ('{"legs": {"left": {}}}', "not a gait report"),
                                           ("[1, 2]", "not a gait report")])
def test_a_bad_gait_json_is_one_line_naming_the_problem(tmp_path, text, problem):
    from planargait.gait.report import GaitReport

    path = tmp_path / "gait.json"
    path.write_text(text)
    with pytest.raises(InputError, match=problem):
        GaitReport.load(path)
    with pytest.raises(InputError, match="no such file"):
        GaitReport.load(tmp_path / "missing.json")
