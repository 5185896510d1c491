import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planargait.errors import InputError
from planargait.gait.angles import elevation_angles_deg
from planargait.gait.kinematics import (
    KinematicReference,
    angle_between_normals_deg,
    ankle_angle_deg,
    cycle_waveforms,
    knee_flexion_deg,
    leg_kinematics,
    torso_pitch_summary,
    waveform_r,
    waveform_rms_deg,
)
from planargait.gait.markers import recording_from_markers
from planargait.gait.reference import human_kinematic_reference, human_trial_path
from planargait.gait.report import gait_report
from planargait.gait.synthetic import planar_angles_deg, points_from_angles, synthetic_trajectory
from planargait.gait.trajectory import recording_from_trajectory
from planargait.gait.trc import read_trc


def _pose(thigh_deg, shank_deg, foot_deg):
    return points_from_angles(np.array([thigh_deg, shank_deg, foot_deg], float), np.array([0.0, 0.0, 1.0]))


def test_joint_angles_of_known_poses():
    straight = elevation_angles_deg(_pose(0.0, 0.0, 90.0))  # standing: leg vertical, foot flat
    assert knee_flexion_deg(straight) == pytest.approx(0.0, abs=1e-9)
    assert ankle_angle_deg(straight) == pytest.approx(0.0, abs=1e-9)
    swing = elevation_angles_deg(_pose(30.0, -30.0, 45.0))  # knee ahead, ankle behind: flexed 60
    assert knee_flexion_deg(swing) == pytest.approx(60.0)
    assert ankle_angle_deg(swing) == pytest.approx(45.0 + 30.0 - 90.0)  # toes down: plantarflexion
    lean = elevation_angles_deg(_pose(0.0, -10.0, 90.0))  # tibia over a flat foot: dorsiflexion
    assert ankle_angle_deg(lean) == pytest.approx(10.0)


def test_waveform_comparisons_known_answers():
    x = np.linspace(0, 2 * np.pi, 101)
    curve = 20 * np.sin(x)
    assert waveform_rms_deg(curve + 5.0, curve) == pytest.approx(5.0)
    assert waveform_r(3 * curve + 7.0, curve) == pytest.approx(1.0)
    assert waveform_r(-curve, curve) == pytest.approx(-1.0)
    assert waveform_r(np.full(101, 4.0), curve) is None
    u3 = np.array([0.2, -0.78, 0.59])
    assert angle_between_normals_deg(u3, -u3) == pytest.approx(0.0, abs=1e-6)
    assert angle_between_normals_deg([1, 0, 0], [0, 0, 1]) == pytest.approx(90.0)
    assert angle_between_normals_deg([1, 0, 0], [1, 1, 0]) == pytest.approx(45.0)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.integers(min_value=40, max_value=160), min_size=1, max_size=5))
def test_cycles_of_any_length_resample_to_the_same_shape(lengths):
    """Cycles of one shape at different cadences: the cycle-mean waveform is that shape."""
    samples, strikes = [], [0]
    for n in lengths:
        phase = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
        samples.append(planar_angles_deg(phase))
        strikes.append(strikes[-1] + n)
    angles = np.concatenate([*samples, planar_angles_deg(np.zeros(1))])  # the last strike's sample
    spans = list(zip(strikes[:-1], strikes[1:]))
    waves = cycle_waveforms(angles, spans)
    assert waves.shape == (len(lengths), 101, 3)
    expected = planar_angles_deg(np.linspace(0.0, 2 * np.pi, 101))
    # Linear interpolation of a smooth curve sampled at >= 40 points per cycle.
    np.testing.assert_allclose(waves.mean(axis=0), expected, atol=0.25)


def test_cycles_with_a_gap_or_too_short_are_left_out():
    angles = planar_angles_deg(np.linspace(0, 6 * np.pi, 150))
    angles[10] = np.nan
    assert cycle_waveforms(angles, [(0, 50), (50, 100), (100, 101)]).shape == (1, 101, 3)


def _reference_of(waveform: np.ndarray) -> KinematicReference:
    return KinematicReference("self", waveform, np.zeros_like(waveform), np.zeros(101), np.array([0.0, 0.0, 1.0]), 1,
                              measures={})


def test_a_gait_against_its_own_waveform_has_rms_0_and_r_1():
    angles = planar_angles_deg(np.linspace(0, 4 * np.pi, 201))
    spans = [(0, 100), (100, 200)]
    own = cycle_waveforms(angles, spans).mean(axis=0)
    result = leg_kinematics(angles, spans, np.zeros(201, bool), [0.0, 0.0, 1.0], _reference_of(own))
    assert result["kinematic_cycles"] == 2
    assert all(v == pytest.approx(0.0, abs=1e-9) for v in result["waveform_rms_deg"].values())
    assert all(v == pytest.approx(1.0) for v in result["waveform_r"].values())
    assert result["u3_reference_angle_deg"] == pytest.approx(0.0)
    assert result["knee_peak_deg"] == pytest.approx(knee_flexion_deg(own).max())
    assert result["hip_range_deg"] == pytest.approx(np.ptp(own[:, 0]))
    assert result["ankle_toe_off_deg"] is None  # no toe off in the data


def test_torso_pitch_summary():
    assert torso_pitch_summary(np.array([-2.0, 1.0, np.nan, 4.0])) == {
        "torso_pitch_mean_deg": 1.0, "torso_pitch_min_deg": -2.0, "torso_pitch_max_deg": 4.0,
        "torso_pitch_range_deg": 6.0}
    assert set(torso_pitch_summary(None).values()) == {None}


def test_the_human_reference_and_the_spec_agreement_of_walk1s_legs():
    """SPEC 2.6: walk1's legs against the human reference: r >= 0.996 and RMS <= 5 deg."""
    reference = human_kinematic_reference()
    assert reference.cycles == 2 and "walk1 left" in reference.name
    assert reference.mean_deg.shape == reference.sd_deg.shape == (101, 3)
    assert 50.0 < reference.measures["knee_peak_deg"][0] < 60.0
    report = gait_report(recording_from_markers(read_trc(human_trial_path("walk1"))))
    for leg in report.legs.values():
        assert min(leg.waveform_r.values()) >= 0.996
        assert max(leg.waveform_rms_deg.values()) <= 5.0
        assert 50.0 < leg.knee_peak_deg < 60.0
        assert leg.u3_reference_angle_deg < 5.0
    assert report.kinematic_reference == reference.name
    assert report.torso_pitch_mean_deg is None  # the trials have no trunk marker


def test_simulated_report_has_torso_pitch_in_degrees_and_no_comparison_without_reference():
    arrays = synthetic_trajectory(steps=400)
    arrays["torso_pitch"] = np.full(400, 0.1)
    recording = recording_from_trajectory(arrays)
    report = gait_report(recording, kinematic_reference=None)
    assert report.torso_pitch_mean_deg == pytest.approx(np.degrees(0.1))
    assert report.torso_pitch_range_deg == pytest.approx(0.0)
    assert report.kinematic_reference is None
    left = report.legs["left"]
    assert left.waveform_rms_deg is None and left.knee_peak_deg is not None and left.kinematic_cycles >= 4
    with pytest.raises(InputError):
        gait_report(recording, kinematic_reference="robot")
