import numpy as np

from planargait.gait.report import gait_report
from planargait.gait.synthetic import synthetic_trajectory
from planargait.gait.trajectory import recording_from_trajectory
from planargait.report.figures import cycle_angles_figure, cycle_curves, elevation_loop_figure, save_figure


def _data(steps=400):
    recording = recording_from_trajectory(synthetic_trajectory(steps=steps))
    return recording, gait_report(recording)


def _by_gid(figure, gid):
    return [artist for axes in figure.axes for artist in axes.get_children() if artist.get_gid() == gid]


def test_loop_figure_content():
    recording, report = _data()
    figure = elevation_loop_figure(recording, report)
    axes3d = [a for a in figure.axes if a.name == "3d"]
    assert len(axes3d) == 4
    assert all(a.get_xlabel() == "thigh (deg)" and a.get_zlabel() == "foot (deg)" for a in axes3d)
    for leg, columns in ((0, axes3d[:2]), (1, axes3d[2:])):
        spans = report.legs[("left", "right")[leg]]
        used = np.zeros(recording.steps, bool)
        first = np.flatnonzero(recording.heel_strike[:, leg])
        used[first[0] : first[-1] + 1] = True
        for axes in columns:
            strikes = [c for c in axes.get_children() if c.get_gid() == "heel_strike"][0]
            offs = [c for c in axes.get_children() if c.get_gid() == "toe_off"][0]
            assert len(strikes.get_offsets()) == (recording.heel_strike[:, leg] & used).sum() == spans.heel_strikes
            assert len(offs.get_offsets()) == (recording.toe_off[:, leg] & used).sum()
    # The drawn plane passes through the loop: the synthetic loop is exactly planar.
    outline = _by_gid(figure, "plane_outline")[0]
    x, y, z = outline.get_data_3d()
    from planargait.gait.synthetic import PLANE_A, PLANE_B, PLANE_C
    np.testing.assert_allclose(z, PLANE_A * np.asarray(x) + PLANE_B * np.asarray(y) + PLANE_C, atol=1e-6)


def test_cycle_figure_and_curves():
    recording, report = _data()
    curves = cycle_curves(recording, report, 0)
    assert curves.shape == (report.legs["left"].cycles, 101, 3)
    figure = cycle_angles_figure(recording, report)
    assert [a.get_title() for a in figure.axes] == ["thigh elevation", "shank elevation", "foot elevation"]
    assert all(len(a.get_lines()) == 2 for a in figure.axes)  # mean curve per leg
    assert "% gait cycle" in figure.axes[0].get_xlabel()


def test_save_writes_png_and_svg(tmp_path):
    recording, report = _data()
    paths = save_figure(cycle_angles_figure(recording, report), tmp_path / "cycle")
    assert [p.suffix for p in paths] == [".png", ".svg"]
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "<svg" in paths[1].read_text()[:500]
    assert not list(tmp_path.glob(".*"))


def test_a_figure_drawn_again_from_the_same_data_is_the_same_file(tmp_path):
    # scripts/rebuild_results.py redraws the committed figures; a date or random ids would churn them.
    recording, report = _data()
    first = save_figure(cycle_angles_figure(recording, report), tmp_path / "a")
    second = save_figure(cycle_angles_figure(recording, report), tmp_path / "b")
    assert [p.read_bytes() for p in first] == [p.read_bytes() for p in second]


def test_human_reference_curves_and_attribution():
    from planargait.report.analysis import human_reference

    recording, report = _data()
    figure = cycle_angles_figure(recording, report, reference=human_reference("walk1"))
    assert all(len(a.get_lines()) == 4 for a in figure.axes)  # robot L/R + human L/R
    credits = [t.get_text() for t in figure.texts if t.get_gid() == "attribution"]
    assert credits and "CC BY 4.0" in credits[0]
    assert not [t for t in cycle_angles_figure(recording, report).texts if t.get_gid() == "attribution"]


def test_loop_with_the_human_reference_in_the_same_axes():
    from planargait.report.analysis import human_reference

    recording, report = _data()
    figure = elevation_loop_figure(recording, report, reference=human_reference("walk1"))
    assert len(_by_gid(figure, "reference_loop")) == 4
    assert any("CC BY 4.0" in t.get_text() for t in figure.texts)


def test_contact_pattern_marks_every_event():
    from planargait.gait.synthetic import synthetic_trajectory
    from planargait.report.figures import contact_pattern_figure

    arrays = synthetic_trajectory(steps=300)
    recording = recording_from_trajectory(arrays)
    figure = contact_pattern_figure(recording, arrays["contact_s_min"], arrays["contact_s_max"], max_seconds=None)
    for leg, axes in enumerate(figure.axes[:2]):
        strikes = [c for c in axes.get_children() if c.get_gid() == "heel_strike"][0]
        offs = [c for c in axes.get_children() if c.get_gid() == "toe_off"][0]
        assert len(strikes.get_offsets()) == recording.heel_strike[:, leg].sum()
        assert len(offs.get_offsets()) == recording.toe_off[:, leg].sum()
    assert [t.get_text() for t in figure.axes[0].get_yticklabels()] == ["heel", "mid", "toe"]


def test_learning_curves_single_run_and_seeds():
    from planargait.report.curves import learning_curves_figure

    x = np.arange(1, 51, dtype=float)
    run = {"episodes": x, "env_steps": x * 20, "episode_length": 20 + x, "return": x * 2, "policy_loss": -x}
    figure = learning_curves_figure({"one": [run]}, x_key="episodes")
    assert [a.get_title() for a in figure.axes] == ["steps per episode", "return per episode", "policy loss"]
    assert {line.get_gid() for line in figure.axes[1].get_lines()} == {"raw:one", "smooth:one"}
    figure = learning_curves_figure({"seeds": [run, {**run, "return": x * 3}]}, x_key="episodes")
    assert [line.get_gid() for line in figure.axes[1].get_lines()] == ["mean:seeds"]


def test_motion_figure_labels():
    from planargait.report.figures import motion_figure

    frames = [np.full((60, 80, 3), 200, np.uint8) for _ in range(5)]
    figure = motion_figure(frames, [f"({i})" for i in range(1, 6)], "title")
    assert [t.get_text() for t in figure.texts] == ["(1)", "(2)", "(3)", "(4)", "(5)", "title"]


def test_kinematics_figure_draws_both_legs_on_the_human_band():
    from planargait.gait.reference import human_kinematic_reference
    from planargait.report.figures import kinematics_figure

    recording, report = _data()
    figure = kinematics_figure(report, human_kinematic_reference(), "synthetic")
    assert [a.get_title() for a in figure.axes] == ["thigh elevation", "shank elevation", "foot elevation",
                                                   "knee flexion (thigh - shank)"]
    for k, axes in enumerate(figure.axes):
        labels = [line.get_label() for line in axes.get_lines()]
        assert sum(label.startswith(("left", "right")) for label in labels) == 2
        left = next(line for line in axes.get_lines() if line.get_label().startswith("left"))
        expected = report.legs["left"].waveform_deg
        values = (np.asarray(expected["thigh"]) - np.asarray(expected["shank"])) if k == 3 \
            else np.asarray(expected[("thigh", "shank", "foot")[k]])
        np.testing.assert_allclose(left.get_ydata(), values)
    assert "RMS" in figure.axes[0].get_lines()[1].get_label()
    assert "CC BY 4.0" in " ".join(t.get_text() for t in figure.texts)
