"""``planargait demo``: the shipped walkers evaluated, compared with the paper and human data, in a minute.

With shipped walkers (``planargait/data/policies``): one walker per method
(``humanlike-kinematic-*``, human in its joints as well as its events, ``humanlike-*``, ``proposed-*``,
``comparative-*``; PPO preferred) is evaluated
for one episode with every figure (and a video of the first one), the bundled
human trial is analysed, and one report compares them. Without shipped walkers:
the human trials only.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from planargait.learn.shipped import shipped_names

PREFERENCE = ("ppo", "sac", "reinforce")
METHODS = ("humanlike-kinematic", "humanlike", "proposed", "comparative")


@dataclass
class DemoResult:
    out: Path
    walkers: list[str]
    folders: list[Path]
    report: Path | None


def demo_walkers() -> list[str]:
    """One shipped walker per method, in METHODS order: PPO if shipped, else SAC, else REINFORCE."""
    names = shipped_names()
    chosen = []
    for method in METHODS:
        for algo in PREFERENCE:
            if f"{method}-{algo}" in names:
                chosen.append(f"{method}-{algo}")
                break
    return chosen


def run_demo(out: Path, video: bool = True, progress=print) -> DemoResult:
    from planargait.pipelines.analysis import analyze
    from planargait.pipelines.evaluation import evaluate
    from planargait.report.document import write_report

    walkers = demo_walkers()
    folders = []
    for name in walkers:
        progress(f"evaluating the shipped walker {name} ...")
        evaluate(name, out=out / name, episodes=1, seed=0, figures=True,
                 video=video and name == walkers[0], video_every=4, video_size=(320, 240))
        folders.append(out / name)
    progress("analysing the bundled human trial walk1 ...")
    analyze("human:walk1", out / "human-walk1")
    folders.append(out / "human-walk1")
    report = None
    if walkers:
        write_report(folders, out / "report")
        report = out / "report" / "report.html"
    return DemoResult(out, walkers, folders, report)
