"""Staged, all-or-nothing output folders (planargait.atomic)."""

import pytest

from planargait.atomic import staged_folder


def _stage(target, files, replace=False):
    with staged_folder(target, replace=replace) as staging:
        for name, text in files.items():
            (staging / name).parent.mkdir(parents=True, exist_ok=True)
            (staging / name).write_text(text)


def test_a_second_write_into_the_same_folder_replaces_its_subfolders(tmp_path):
    out = tmp_path / "report"
    _stage(out, {"report.md": "one", "figures/a.png": "a", "figures/old.png": "old"})
    (out / "notes.txt").write_text("mine")
    _stage(out, {"report.md": "two", "figures/a.png": "a2"})
    assert (out / "report.md").read_text() == "two" and (out / "figures" / "a.png").read_text() == "a2"
    assert not (out / "figures" / "old.png").exists()  # a figure folder is the new one as a whole
    assert (out / "notes.txt").read_text() == "mine"  # files the stage does not write stay
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]  # no staging or old folders left


def test_a_failed_stage_publishes_nothing(tmp_path):
    out = tmp_path / "report"
    _stage(out, {"report.md": "one"})
    with pytest.raises(RuntimeError), staged_folder(out) as staging:
        (staging / "report.md").write_text("half")
        raise RuntimeError("boom")
    assert (out / "report.md").read_text() == "one"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]


def test_replace_swaps_the_whole_folder(tmp_path):
    out = tmp_path / "evaluation"
    _stage(out, {"a.json": "1", "episode_000/x": "x"}, replace=True)
    _stage(out, {"b.json": "2"}, replace=True)
    assert sorted(p.name for p in out.iterdir()) == ["b.json"]
