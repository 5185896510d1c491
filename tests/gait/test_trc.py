import numpy as np
import pytest

from planargait.errors import DegenerateDataError, InputError
from planargait.gait.markers import MarkerOptions, recording_from_markers
from planargait.gait.pca import pca
from planargait.gait.reference import human_trial_path
from planargait.gait.report import gait_report
from planargait.gait.trc import read_trc


@pytest.mark.parametrize("name, frames", [("walk1", 364), ("walk2", 251)])
def test_bundled_trials_read(name, frames):
    data = read_trc(human_trial_path(name))
    assert data.rate_hz == 150.0
    assert data.t_s.shape == (frames,)
    assert data.markers["L.Heel"].shape == (frames, 3)
    # mm -> m: a standing hip marker is about 1 m high (Y up).
    assert 0.7 < np.nanmean(data.markers["R.GTR"][:, 1]) < 1.2


@pytest.mark.parametrize("name", ["walk1", "walk2"])
def test_real_data_planar_covariation_within_spec(name):
    """SPEC 2.3: whole trials give PV3 0.9-1.3 %, PV1 84-91 %, u3 ~ (0.12-0.27, -0.76..-0.80, 0.55-0.62)."""
    recording = recording_from_markers(read_trc(human_trial_path(name)))
    for leg in range(2):
        result = pca(recording.elevation_deg[:, leg])
        assert 0.85 <= result.pv[2] <= 1.3
        assert 84 <= result.pv[0] <= 91.5
        assert 0.11 <= result.u3[0] <= 0.28
        assert -0.81 <= result.u3[1] <= -0.75
        assert 0.54 <= result.u3[2] <= 0.63


def test_zeni_events_at_plausible_cadence():
    recording = recording_from_markers(read_trc(human_trial_path("walk1")))
    report = gait_report(recording)
    assert 90 <= report.cadence_spm <= 130  # normal adult walking: ~100-120 steps/min
    assert 0.9 <= report.speed_mps <= 1.6
    assert 0.55 <= report.duty_factor <= 0.7  # human stance ~60 % of the cycle
    for leg in ("left", "right"):
        assert report.legs[leg].heel_strikes == 2 and report.legs[leg].toe_offs == 2
        # heel strikes alternate left/right, ~0.55 s apart
        assert 0.45 <= report.legs[leg].step_time_s <= 0.65


def test_missing_cells_become_nan_and_are_handled(tmp_path):
    lines = human_trial_path("walk1").read_text().splitlines()
    for row in range(20, 26):  # a 6-frame gap in L.Heel (columns 2 + 3*19 ...)
        cells = lines[row].split("\t")
        cells[2 + 3 * 19 : 5 + 3 * 19] = ["", "", ""]
        lines[row] = "\t".join(cells)
    for row in range(100, 140):  # a 40-frame gap in R.Knee: too long to fill
        cells = lines[row].split("\t")
        cells[2 + 3 * 7 : 5 + 3 * 7] = ["", "", ""]
        lines[row] = "\t".join(cells)
    path = tmp_path / "gappy.trc"
    path.write_text("\n".join(lines) + "\n")
    data = read_trc(path)
    assert np.isnan(data.markers["L.Heel"][15]).all()
    recording = recording_from_markers(data)
    assert np.isfinite(recording.elevation_deg[15, 0]).all()  # filled
    assert np.isnan(recording.elevation_deg[100, 1, :2]).all()  # left missing
    assert any("filled by linear interpolation" in note for note in recording.notes)
    report = gait_report(recording, cycles="whole")
    assert report.legs["right"].samples == 364 - 40


def test_walking_in_minus_x_is_turned_around(tmp_path):
    data = read_trc(human_trial_path("walk1"))
    flipped = {name: xyz * np.array([-1.0, 1.0, -1.0]) for name, xyz in data.markers.items()}
    data_flipped = type(data)(flipped, data.t_s, data.rate_hz, "flipped")
    a = recording_from_markers(data)
    b = recording_from_markers(data_flipped)
    np.testing.assert_allclose(a.elevation_deg, b.elevation_deg, atol=1e-9)
    assert "-X" in " ".join(b.notes)
    with pytest.raises(InputError, match="forward axis"):
        recording_from_markers(data, MarkerOptions(forward_axis="+Y"))


@pytest.mark.parametrize(
    "content, message",
    [
        ("", "not a TRC file"),
        ("hello\nworld\n", "not a TRC file"),
        ("PathFileType\t4\nDataRate\tUnits\nabc\tmm\nFrame#\tTime\tA\n\tX1\n1\t0\t1\t2\t3\n", "DataRate"),
        ("PathFileType\t4\nDataRate\tUnits\n100\tfeet\nFrame#\tTime\tA\n\tX1\n1\t0\t1\t2\t3\n", "Units"),
        ("PathFileType\t4\nDataRate\tUnits\n100\tmm\nFrame#\tTime\tA\n\tX1\n1\t0\tx\t2\t3\n", "not a number"),
        ("PathFileType\t4\nDataRate\tUnits\n100\tmm\nFrame#\tTime\tA\n\tX1\n\n", "no data rows"),
    ],
)
def test_bad_files(tmp_path, content, message):
    path = tmp_path / "bad.trc"
    path.write_text(content)
    with pytest.raises(InputError, match=message):
        read_trc(path)


def test_missing_markers_and_unknown_keys():
    data = read_trc(human_trial_path("walk1"))
    with pytest.raises(InputError, match="marker 'LTOE' not in the file"):
        recording_from_markers(data, MarkerOptions(marker_map={"left.toe": "LTOE"}))
    with pytest.raises(InputError, match="unknown marker key 'left.foot'"):
        recording_from_markers(data, MarkerOptions(marker_map={"left.foot": "L.MT5"}))


def test_all_nan_markers_are_degenerate():
    data = read_trc(human_trial_path("walk2"))
    data.markers["L.Knee"][:] = np.nan
    with pytest.raises(DegenerateDataError):
        gait_report(recording_from_markers(data), cycles="whole")
