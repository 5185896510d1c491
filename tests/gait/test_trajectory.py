import numpy as np
import pytest

from planargait.errors import DegenerateDataError, InputError
from planargait.gait.loading import load_recording
from planargait.gait.trajectory import load_trajectory, recording_from_trajectory, save_trajectory


def test_round_trip(tmp_path, trajectory):
    path = save_trajectory(tmp_path / "trajectory.npz", trajectory)
    loaded = load_trajectory(path)
    for key, value in trajectory.items():
        np.testing.assert_array_equal(loaded[key], value)
    assert not list(tmp_path.glob(".*"))  # no temporary file left behind


def test_events_are_detected_again_from_raw_contact(trajectory):
    recording = recording_from_trajectory(trajectory)
    assert recording.heel_strike[:, 0].sum() == recording.touchdown[:, 0].sum() > 10
    assert recording.fell is False and recording.mass_kg == 30.0


def test_stored_events_are_used_without_raw_contact(trajectory):
    events = recording_from_trajectory(trajectory)
    stored = {k: v for k, v in trajectory.items() if k not in ("contact", "contact_s_min", "contact_s_max")}
    stored.update(heel_strike=events.heel_strike, toe_off=events.toe_off,
                  touchdown=events.touchdown, liftoff=events.liftoff)
    recording = recording_from_trajectory(stored)
    np.testing.assert_array_equal(recording.heel_strike, events.heel_strike)
    assert "as stored" in recording.notes[0]


def test_truncated_file(tmp_path, trajectory):
    path = save_trajectory(tmp_path / "trajectory.npz", trajectory)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(InputError, match="truncated"):
        load_trajectory(path)


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda a: a.pop("t"), "missing array 't'"),
        (lambda a: a.update(t=np.zeros(0)), "non-empty"),
        (lambda a: a.update(elevation=np.zeros((5, 2, 3))), "'elevation' has shape"),
        (lambda a: a.update(t=np.full(a["t"].shape, np.nan)), "NaN or Inf"),
        (lambda a: [a.pop(k) for k in ("contact", "contact_s_min", "contact_s_max")], "no gait events"),
    ],
)
def test_bad_arrays(tmp_path, trajectory, change, message):
    change(trajectory)
    path = tmp_path / "bad.npz"
    np.savez(path, **trajectory)
    with pytest.raises(InputError, match=message):
        load_trajectory(path)


def test_all_nan_elevation_is_degenerate(trajectory):
    trajectory["elevation"][:] = np.nan
    with pytest.raises(DegenerateDataError, match="no usable angles"):
        recording_from_trajectory(trajectory)


def test_load_recording_dispatch(tmp_path, trajectory):
    with pytest.raises(InputError, match="unknown file type '.csv'"):
        load_recording(tmp_path / "x.csv")
    with pytest.raises(InputError, match="no such file"):
        load_recording(tmp_path / "missing.npz")
    path = save_trajectory(tmp_path / "t.npz", trajectory)
    assert load_recording(path).kind == "simulation"
