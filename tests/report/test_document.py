"""The HTML/Markdown report: every section and value, images embedded, checked in a real browser."""

import base64
import json
import re
import shutil
import subprocess

import pytest

from planargait.errors import InputError
from planargait.pipelines import evaluate
from planargait.learn import TrainConfig, train
from planargait.pipelines import analyze
from planargait.report.document import load_view, write_report


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    root = tmp_path_factory.mktemp("report")
    run = root / "run"
    train(TrainConfig(episodes=2), out=run)
    evaluate(run, episodes=2)
    analyze("human:walk1", root / "walk1")
    return run, root / "walk1"


def test_report_sections_values_and_images(inputs, tmp_path):
    run, human = inputs
    files = write_report([run, human], tmp_path / "report")
    assert {p.name for p in files} == {"figures", "report.html", "report.md"}
    page = (tmp_path / "report" / "report.html").read_text()
    for section in ("Planar covariation: PCA contributions", "Comparison", "Figures", "paper Table 5",
                    "paper Table 6", "Table 1", "bundled trial walk1", "CC BY 4.0"):
        assert section in page, section
    gait = json.loads((run / "evaluation" / "gait.json").read_text())
    for leg in ("left", "right"):
        for value in gait["legs"][leg]["pv"]:
            assert f"{value:.1f}" in page
    assert f"{gait['steps']:.0f}" in page
    images = re.findall(r"src='data:image/png;base64,([^']+)'", page)
    assert len(images) == len(list((run / "evaluation" / "figures").glob("*.png"))) + len(list(human.glob("*.png")))
    assert "knee peak, left (deg)" in page and "thigh waveform r, right" in page
    engine_row = page[page.index("physics engine"):].split("</tr>")[0]
    assert "pybullet" in engine_row and "motion capture" in engine_row
    assert all(base64.b64decode(i)[:4] == b"\x89PNG" for i in images)
    markdown = (tmp_path / "report" / "report.md").read_text()
    assert "## Comparison" in markdown and "figures/" in markdown
    for link in re.findall(r"\]\((figures/[^)]+)\)", markdown):
        assert (tmp_path / "report" / link).is_file()


def test_report_bad_input(tmp_path, inputs):
    run, _ = inputs
    with pytest.raises(InputError, match="not a folder"):
        write_report([tmp_path / "missing"], tmp_path / "out")
    with pytest.raises(InputError, match="no gait.json"):
        write_report([tmp_path], tmp_path / "out")
    bare = tmp_path / "bare_run"
    shutil.copytree(run, bare, ignore=shutil.ignore_patterns("evaluation"))
    with pytest.raises(InputError, match="has no evaluation yet"):
        load_view(bare)
    assert not (tmp_path / "out").exists()


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed (make setup installs it as root)")
def test_report_renders_in_headless_chromium(inputs, tmp_path):
    run, human = inputs
    write_report([run, human], tmp_path / "report")
    page = tmp_path / "report" / "report.html"
    result = subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         f"--user-data-dir={tmp_path / 'profile'}", "--enable-logging=stderr", "--v=0",
         "--virtual-time-budget=5000", "--dump-dom", page.as_uri()],
        capture_output=True, text=True, timeout=120,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    loaded = re.search(r'data-images-loaded="(\d+)/(\d+)"', result.stdout)
    assert loaded, "the page's load script did not run"
    assert loaded.group(1) == loaded.group(2) and int(loaded.group(2)) > 5
    assert "Uncaught" not in result.stderr and "SyntaxError" not in result.stderr


def test_two_runs_get_learning_curves_across_runs_and_highlights(tmp_path):
    runs = []
    for seed in (0, 1):
        run = tmp_path / f"run{seed}"
        train(TrainConfig(episodes=3, seed=seed), out=run)
        evaluate(run, episodes=1, figures=False)
        runs.append(run)
    write_report(runs, tmp_path / "report")
    page = (tmp_path / "report" / "report.html").read_text()
    assert "Learning curves across runs" in page
    assert (tmp_path / "report" / "figures" / "learning_curves_comparison.png").is_file()
    assert "proposed (reinforce) #2" in page


def test_winner_needs_a_meaningful_margin():
    from planargait.report.document import _winner

    assert _winner([0.9, 0.5], "high", 0.1) == 0
    assert _winner([0.9, 0.85], "high", 0.1) is None
    assert _winner([1.0, 2.5], 1.3, 0.1) == 0
    assert _winner([3.0, None], "low", 0.5) is None


def test_a_shipped_variant_reads_apart_from_its_presets_walker():
    from planargait.report.document import walker_label

    assert walker_label({"preset": "humanlike", "algo": "ppo", "policy": "humanlike-ppo"}) == "humanlike (ppo)"
    assert walker_label({"preset": "humanlike", "algo": "ppo", "policy": "humanlike-kinematic-ppo"}) == \
        "humanlike kinematic (ppo)"
    assert walker_label({"preset": "humanlike", "algo": "ppo", "policy": "runs/humanlike-x-ppo"}) == "humanlike (ppo)"
    assert walker_label({"preset": "proposed", "algo": "ppo"}) == "proposed (ppo)"
    from planargait.learn.shipped import shipped_root

    folder = str(shipped_root() / "humanlike-kinematic-ppo")  # what an evaluation by name records
    assert walker_label({"preset": "humanlike", "algo": "ppo", "policy": folder}) == "humanlike kinematic (ppo)"
