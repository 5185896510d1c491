"""Property-based fuzzing of every reader: any input gives a result or the clean one-line error."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planargait.errors import PlanarGaitError
from planargait.gait.markers import recording_from_markers
from planargait.gait.report import gait_report
from planargait.gait.trajectory import load_trajectory, recording_from_trajectory
from planargait.gait.trc import read_trc
from planargait.learn.config import config_from_dict
from planargait.sweep.spec import parse_sweep

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

cells = st.one_of(st.just(""), st.floats(allow_nan=True, allow_infinity=True).map(str), st.text(max_size=5))


REQUIRED = ["L.GTR", "L.Knee", "L.Ankle", "L.Heel", "L.MT5", "R.GTR", "R.Knee", "R.Ankle", "R.Heel", "R.MT5",
            "L.PSIS", "R.PSIS"]
_float = st.floats(-2000, 2000).map(lambda v: f"{v:.3f}")
numbers = st.one_of(*([_float] * 12), st.just(""), st.just("nan"), st.just("inf"))


@st.composite
def trc_texts(draw):
    """Mostly well-formed files with odd contents (gaps, NaN, constant or short data), sometimes mangled ones."""
    # Hypothesis starts from the simplest draws (0, the first choice): those give
    # well-formed files, and it moves on to mangled ones from there.
    names = REQUIRED.copy() if draw(st.integers(0, 9)) < 9 else draw(
        st.lists(st.sampled_from(REQUIRED + ["X"]), max_size=13, unique=True))
    rate = draw(st.sampled_from(["150", "100", "150", "0", "-1", "abc", ""]))
    units = draw(st.sampled_from(["mm", "m", "mm", "cm", "ft"]))
    rows = draw(st.integers(1, 40))
    constant = draw(st.booleans())
    lines = ["PathFileType\t4\t(X/Y/Z)\tx.trc", "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits",
             f"{rate}\t150\t{rows}\t{len(names)}\t{units}",
             "Frame#\tTime\t" + "\t\t\t".join(names), "\t\t" + "\t".join(f"X{i}\tY{i}\tZ{i}" for i in range(len(names)))]
    first = draw(st.lists(numbers, min_size=3 * len(names), max_size=3 * len(names)))
    for row in range(rows):
        short = draw(st.integers(0, 9)) == 9
        values = first if constant else draw(st.lists(numbers, min_size=0 if short else 3 * len(names),
                                                      max_size=3 * len(names) + 2))
        lines.append("\t".join([str(row + 1), f"{row / 150:.3f}", *values]))
    if draw(st.integers(0, 9)) == 9:
        lines = lines[: draw(st.integers(0, len(lines)))]
    return "\n".join(lines)


@SETTINGS
@given(trc_texts())
def test_trc_reader_never_crashes(tmp_path, text):
    path = tmp_path / "fuzz.trc"
    path.write_text(text)
    try:
        gait_report(recording_from_markers(read_trc(path)), require_cycles=False)
    except PlanarGaitError:
        pass


shapes = st.sampled_from([(), (0,), (5,), (5, 2), (5, 2, 3), (4, 2, 3), (5, 2, 5, 3), (5, 6), (5, 3), (3, 2, 2)])
keys = st.sampled_from(["t", "elevation", "points", "contact", "contact_s_min", "contact_s_max", "heel_strike",
                        "toe_off", "touchdown", "liftoff", "torso_xyz", "joint_speeds", "torques", "mass_kg",
                        "terminated", "qpos", "reward_names", "dt", "other"])
values = st.sampled_from([0.0, 1.0, np.nan, np.inf, -3.5, 90.0])


@SETTINGS
@given(st.dictionaries(keys, st.tuples(shapes, values, st.sampled_from(["float", "bool", "int", "str"])), max_size=12))
def test_trajectory_reader_never_crashes(tmp_path, spec):
    arrays = {}
    for key, (shape, value, kind) in spec.items():
        if kind == "str":
            arrays[key] = np.full(shape, "x")
        else:
            array = np.full(shape, value)
            arrays[key] = array.astype(kind) if kind != "float" and np.isfinite(value) else array
    path = tmp_path / "fuzz.npz"
    np.savez(path, **arrays)
    try:
        gait_report(recording_from_trajectory(load_trajectory(path)), require_cycles=False)
    except PlanarGaitError:
        pass


scalars = st.one_of(st.integers(-5, 10**7), st.floats(allow_nan=True), st.text(max_size=8), st.booleans(),
                    st.lists(st.integers(-3, 300), max_size=4))
config_keys = st.sampled_from(["preset", "algo", "seed", "episodes", "steps", "envs", "vec_env", "reward_weights",
                               "env", "reinforce", "ppo", "sac", "checkpoint_every_s", "bogus"])
nested = st.recursive(scalars, lambda children: st.dictionaries(
    st.sampled_from(["gamma", "policy_lr", "planar", "n_steps", "activation", "policy_hidden", "x"]), children,
    max_size=3), max_leaves=6)


@SETTINGS
@given(st.dictionaries(config_keys, nested, max_size=6))
def test_config_reader_never_crashes(data):
    try:
        config_from_dict(data)
    except PlanarGaitError:
        pass


@SETTINGS
@given(st.dictionaries(st.sampled_from(["name", "base", "grid", "random", "evaluate", "smoke", "extra"]),
                       st.one_of(nested, st.dictionaries(st.sampled_from(["preset", "seed", "samples", "episodes",
                                                                          "reinforce.gamma", "steps"]),
                                                         st.one_of(scalars, st.lists(scalars, max_size=3), nested),
                                                         max_size=3)),
                       max_size=5))
def test_sweep_reader_never_crashes(data):
    try:
        parse_sweep(data)
    except PlanarGaitError:
        pass


def _good_c3d_bytes(tmp_path) -> bytes:
    from c3d_files import walking_markers, write_c3d

    markers, _ = walking_markers(seconds=1.0)
    write_c3d(tmp_path / "good.c3d", markers)
    return (tmp_path / "good.c3d").read_bytes()


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_damaged_c3d_files_give_a_recording_or_one_line(tmp_path, data, monkeypatch):
    import planargait.gait.c3d as c3d_module

    monkeypatch.setattr(c3d_module, "READ_TIMEOUT_S", 5.0)
    good = _good_c3d_bytes(tmp_path)
    damaged = bytearray(good[: data.draw(st.integers(0, len(good)))])
    for _ in range(data.draw(st.integers(0, 20))):
        if damaged:
            damaged[data.draw(st.integers(0, len(damaged) - 1))] = data.draw(st.integers(0, 255))
    (tmp_path / "damaged.c3d").write_bytes(bytes(damaged))
    try:
        recording = recording_from_markers(c3d_module.read_c3d(tmp_path / "damaged.c3d"))
        gait_report(recording, require_cycles=False)
    except PlanarGaitError as error:
        assert "\n" not in str(error)


def test_a_c3d_file_that_sends_the_parser_into_an_endless_loop_ends_in_one_line(tmp_path, monkeypatch):
    import pytest

    import planargait.gait.c3d as c3d_module
    from planargait.errors import InputError

    monkeypatch.setattr(c3d_module, "READ_TIMEOUT_S", 3.0)
    damaged = bytearray(_good_c3d_bytes(tmp_path))
    assert damaged[998] == 7  # a parameter's offset (found by the fuzz test above): 105 makes ezc3d loop
    damaged[998] = 105
    (tmp_path / "loop.c3d").write_bytes(bytes(damaged))
    with pytest.raises(InputError, match="did not finish within 3 s"):
        c3d_module.read_c3d(tmp_path / "loop.c3d")
