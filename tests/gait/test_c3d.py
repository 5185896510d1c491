"""C3D input: files that the tests write with ezc3d, with known angles."""

import ezc3d
import numpy as np
import pytest

from planargait.errors import InputError
from planargait.gait.c3d import read_c3d
from planargait.gait.loading import load_recording
from planargait.gait.markers import MarkerOptions, default_marker_map
from planargait.gait.reference import human_trial_path
from planargait.gait.report import gait_report
from planargait.gait.synthetic import planar_angles_deg, points_from_angles
from planargait.gait.trc import read_trc

RATE_HZ = 100.0


def write_c3d(path, markers: dict[str, np.ndarray], rate_hz: float = RATE_HZ, units: str = "mm") -> None:
    """``markers``: name -> (T, 3) positions in ``units``, already in the file's axes."""
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [rate_hz]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = tuple(markers)
    c3d["parameters"]["POINT"]["UNITS"]["value"] = [units]
    frames = next(iter(markers.values())).shape[0]
    points = np.ones((4, len(markers), frames))
    for index, xyz in enumerate(markers.values()):
        points[:3, index] = xyz.T
    c3d["data"]["points"] = points
    c3d.write(str(path))


def _walking_markers(seconds: float = 4.0, cycle_s: float = 1.1, pitch_deg: float = 6.0):
    """A gait with known elevation angles, Z up and walking along +X, in mm; its angles (T, 2, 3)."""
    t = np.arange(int(seconds * RATE_HZ)) / RATE_HZ
    phase = 2 * np.pi * t[:, None] / cycle_s - np.array([0.0, np.pi])[None, :]
    angles = planar_angles_deg(phase)  # (T, 2, 3)
    hip = np.stack([1.2 * t, np.zeros_like(t), np.full_like(t, 0.95)], axis=-1)
    points = points_from_angles(angles, hip[:, None, :])  # (T, 2, 5, 3) m
    points[:, :, 3, 0] -= 0.05  # the heel marker behind the ankle, as on a foot
    names = default_marker_map()
    markers = {names[f"{leg}.{point}"]: points[:, i, k] * 1000.0
               for i, leg in enumerate(("left", "right")) for k, point in enumerate(("hip", "knee", "ankle", "heel", "toe"))}
    sacrum = hip - [0.1, 0.0, 0.0]
    markers["L.PSIS"] = markers["R.PSIS"] = sacrum * 1000.0
    lean = np.array([np.sin(np.radians(pitch_deg)), 0.0, np.cos(np.radians(pitch_deg))])
    markers["C7"] = (sacrum + 0.55 * lean) * 1000.0
    return markers, angles


def test_a_c3d_file_gives_its_known_angles_events_and_torso_pitch(tmp_path):
    markers, angles = _walking_markers()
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
    trc = read_trc(human_trial_path("walk1"))
    markers = {name: np.stack([xyz[:, 0], -xyz[:, 2], xyz[:, 1]], axis=1) * 1000.0 for name, xyz in trc.markers.items()}
    write_c3d(tmp_path / "walk1.c3d", markers, rate_hz=trc.rate_hz)
    from_c3d = gait_report(load_recording(tmp_path / "walk1.c3d")).to_dict()
    from_trc = gait_report(load_recording(human_trial_path("walk1"))).to_dict()
    for leg in ("left", "right"):
        np.testing.assert_allclose(from_c3d["legs"][leg]["pv"], from_trc["legs"][leg]["pv"], atol=1e-3)
        np.testing.assert_allclose(from_c3d["legs"][leg]["waveform_deg"]["foot"],
                                   from_trc["legs"][leg]["waveform_deg"]["foot"], atol=1e-3)
        assert from_c3d["legs"][leg]["heel_strikes"] == from_trc["legs"][leg]["heel_strikes"]
    assert from_c3d["speed_mps"] == pytest.approx(from_trc["speed_mps"], rel=1e-4)


def test_missing_samples_and_units(tmp_path):
    markers, _ = _walking_markers(seconds=2.0)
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
    markers, _ = _walking_markers(seconds=1.0)
    write_c3d(tmp_path / "inch.c3d", markers, units="in")
    with pytest.raises(InputError, match="unknown POINT:UNITS 'in'"):
        read_c3d(tmp_path / "inch.c3d")
    del markers["C7"]
    write_c3d(tmp_path / "no_trunk.c3d", markers)
    assert load_recording(tmp_path / "no_trunk.c3d").torso_pitch_deg is None
    with pytest.raises(InputError, match="marker 'T10' not in the file"):
        load_recording(tmp_path / "no_trunk.c3d", MarkerOptions(marker_map={"trunk": "T10"}))
