"""C3D input: files that the tests write with ezc3d, with known angles."""

import numpy as np
import pytest

from planargait.errors import InputError
from planargait.gait.c3d import read_c3d
from planargait.gait.loading import load_recording
from planargait.gait.markers import MarkerOptions
from planargait.gait.reference import human_trial_path
from planargait.gait.report import gait_report

from c3d_files import RATE_HZ, walk1_as_c3d, walking_markers, write_c3d

def test_a_c3d_file_gives_its_known_angles_events_and_torso_pitch(tmp_path):
    markers, angles = walking_markers()
    write_c3d(tmp_path / "walk.c3d", markers)
    recording = load_recording(tmp_path / "walk.c3d")
    assert recording.kind == "markers" and recording.t_s[1] == pytest.approx(1 / RATE_HZ)
    # Thigh and shank exactly; the foot line runs heel -> toe with the heel 5 cm behind the ankle.
    np.testing.assert_allclose(recording.elevation_deg[..., :2], angles[..., :2], atol=1e-3)
    assert "vertical axis Z" in " ".join(recording.notes)
    np.testing.assert_allclose(recording.torso_pitch_deg, 6.0, atol=1e-3)
    report = gait_report(recording)
    for leg in report.legs.values():  # Zeni events: one strike per 1.1 s cycle in 4 s
        assert 3 <= leg.heel_strikes <= 4 and leg.cycles >= 2 and leg.kinematic_cycles == leg.cycles
    assert report.torso_pitch_mean_deg == pytest.approx(6.0, abs=1e-3)
    assert report.speed_mps == pytest.approx(1.2, rel=1e-3)


def test_c3d_and_trc_of_the_same_trial_give_the_same_report(tmp_path):
    """The bundled walk1 (TRC, Y up) written as C3D in Z-up axes (x, -z, y) gives the same gait report."""
    walk1_as_c3d(tmp_path / "walk1.c3d")
    from_c3d = gait_report(load_recording(tmp_path / "walk1.c3d")).to_dict()
    from_trc = gait_report(load_recording(human_trial_path("walk1"))).to_dict()
    for leg in ("left", "right"):
        np.testing.assert_allclose(from_c3d["legs"][leg]["pv"], from_trc["legs"][leg]["pv"], atol=1e-3)
        np.testing.assert_allclose(from_c3d["legs"][leg]["waveform_deg"]["foot"],
                                   from_trc["legs"][leg]["waveform_deg"]["foot"], atol=1e-3)
        assert from_c3d["legs"][leg]["heel_strikes"] == from_trc["legs"][leg]["heel_strikes"]
    assert from_c3d["speed_mps"] == pytest.approx(from_trc["speed_mps"], rel=1e-4)


def test_missing_samples_and_units(tmp_path):
    markers, _ = walking_markers(seconds=2.0)
    markers["L.Knee"][50:53] = np.nan
    write_c3d(tmp_path / "gap.c3d", {k: v / 1000.0 for k, v in markers.items()}, units="m")
    data = read_c3d(tmp_path / "gap.c3d")
    assert np.isnan(data.markers["L.Knee"][50:53]).all()
    assert data.markers["L.GTR"][0, 2] == pytest.approx(0.95, abs=1e-6)  # metres stay metres
    recording = load_recording(tmp_path / "gap.c3d")
    assert np.isfinite(recording.elevation_deg[50:53]).all()  # a 3-frame gap is filled
    assert any("filled by linear interpolation" in note for note in recording.notes)


def test_bad_c3d_input_is_one_line(tmp_path):
    (tmp_path / "text.c3d").write_text("not a c3d file\n")
    with pytest.raises(InputError, match="not a readable C3D file"):
        read_c3d(tmp_path / "text.c3d")
    with pytest.raises(InputError, match="no such file"):
        read_c3d(tmp_path / "absent.c3d")
    markers, _ = walking_markers(seconds=1.0)
    write_c3d(tmp_path / "inch.c3d", markers, units="in")
    with pytest.raises(InputError, match="unknown POINT:UNITS 'in'"):
        read_c3d(tmp_path / "inch.c3d")
    del markers["C7"]
    write_c3d(tmp_path / "no_trunk.c3d", markers)
    assert load_recording(tmp_path / "no_trunk.c3d").torso_pitch_deg is None
    with pytest.raises(InputError, match="marker 'T10' not in the file"):
        load_recording(tmp_path / "no_trunk.c3d", MarkerOptions(marker_map={"trunk": "T10"}))
