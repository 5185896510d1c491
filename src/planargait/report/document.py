"""``planargait report``: one self-contained HTML page and a Markdown twin.

Inputs are evaluation folders (``planargait evaluate``), run folders holding an
``evaluation/``, or analysis folders (``planargait analyze``). The page has the
per-leg PCA contributions beside the paper's Tables 5 and 6 and the human
values (Table 1 and the bundled trials), every gait measure, a side-by-side
comparison when there are two or more inputs (the differences that matter are
highlighted), and every figure, embedded so the page works offline.
"""

from __future__ import annotations

import base64
import html
import json
import re
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from planargait import __version__
from planargait.atomic import atomic_write_text, staged_folder
from planargait.errors import InputError
from planargait.gait.angles import SEGMENT_NAMES
from planargait.gait.report import GaitReport
from planargait.gait.reference import HUMAN_ATTRIBUTION, PAPER_LABELS, PAPER_PV, human_reference_pv
from planargait.layout import EVALUATION_DIR, FIGURES_DIR, EvaluationLayout, RunLayout

FIGURE_TITLES = {
    "motion": "Walking motion of one step (paper Figs. 4 and 6; left leg red)",
    "elevation_loop": "Elevation angles in 3-D with the least-squares plane (paper Figs. 5 and 7)",
    "elevation_cycle": "Elevation angles over the gait cycle (grey: human)",
    "joint_angles": "Joint angles over the gait cycle (grey: human, from elevation angles)",
    "kinematics": "Cycle-mean elevation angles and knee flexion on the human band, with RMS and r per segment",
    "contact_pattern": "Foot contact pattern",
    "learning_curves": "Learning curves (paper Figs. 8 and 9)",
}


@dataclass
class ResultView:
    """One input of the report."""

    label: str
    path: Path
    report: GaitReport  # an evaluation's aggregate (with spread) or one analysis
    meta: dict[str, Any] = field(default_factory=dict)
    figures: dict[str, Path] = field(default_factory=dict)


def load_view(path: str | Path) -> ResultView:
    """An evaluation, a run with an evaluation, or an analysis folder."""
    path = Path(path)
    if not path.is_dir():
        raise InputError(f"{path}: not a folder; give an evaluation, run or analysis folder")
    run = RunLayout(path)
    folder = run.evaluation.path if run.is_run() and run.evaluation.path.is_dir() else path
    if run.is_run() and folder is path:
        raise InputError(f"{path}: the run has no evaluation yet; run 'planargait evaluate {path}' first")
    evaluation = EvaluationLayout(folder)
    gait_path = evaluation.gait
    if not gait_path.is_file():
        raise InputError(f"{path}: not an evaluation, run or analysis folder (no gait.json)")
    report = GaitReport.load(gait_path)
    meta_path = evaluation.meta
    meta = json.loads(meta_path.read_text()) if meta_path.is_file() else {}
    figures_dir = evaluation.figures if evaluation.figures.is_dir() else folder
    figures = {p.stem: p for p in sorted(figures_dir.glob("*.png"))}
    label = walker_label(meta) if meta else Path(report.source or path.name).stem
    return ResultView(label=label, path=folder, report=report, meta=meta, figures=figures)


def write_report(paths: list[str | Path], out: str | Path) -> list[Path]:
    """Build ``report.html`` and ``report.md`` (with ``figures/``) in ``out``."""
    if not paths:
        raise InputError("give at least one evaluation, run or analysis folder")
    views = [load_view(p) for p in paths]
    _unique_labels(views)
    out = Path(out)
    with staged_folder(out) as staging:
        for view in views:
            target = staging / FIGURES_DIR / _slug(view.label)
            target.mkdir(parents=True, exist_ok=True)
            for name, png in view.figures.items():
                shutil.copyfile(png, target / png.name)
        curves = _comparison_curves(views, staging / FIGURES_DIR)
        atomic_write_text(staging / "report.html", render_html(views, curves))
        atomic_write_text(staging / "report.md", render_markdown(views, curves))
        names = sorted(p.name for p in staging.iterdir())
    return [out / name for name in names]


# -- content shared by both formats ---------------------------------------------------


def _run_folder(view: ResultView) -> Path | None:
    run = view.path.parent if view.path.name == EVALUATION_DIR else None
    return run if run is not None and RunLayout(run).metrics.is_file() else None


def _comparison_curves(views: list[ResultView], folder: Path) -> Path | None:
    """Learning curves of every run in the report, seeds of one condition as mean and spread."""
    from planargait.report.curves import learning_curves_figure, read_metrics
    from planargait.report.figures import save_figure

    groups: dict[str, list] = {}
    for view in views:
        run = _run_folder(view)
        if run is None:
            continue
        try:
            metrics = read_metrics(RunLayout(run).metrics)
        except InputError:
            continue
        groups.setdefault(view.label.split(" #")[0], []).append(metrics)
    if sum(len(runs) for runs in groups.values()) < 2:
        return None
    folder.mkdir(parents=True, exist_ok=True)
    save_figure(learning_curves_figure(groups), folder / "learning_curves_comparison", formats=("png",))
    return folder / "learning_curves_comparison.png"


def walker_label(meta: dict) -> str:
    """``preset (algo)``; a shipped walker named ``PRESET-VARIANT-ALGO`` (evaluated by its name or from its
    folder) adds its variant, so that two walkers of one preset and learner (``humanlike-ppo``,
    ``humanlike-kinematic-ppo``) read apart."""
    from planargait.learn.shipped import shipped_root

    preset, algo = meta["preset"], meta["algo"]
    policy = Path(str(meta.get("policy", "")))
    shipped = policy.parent == Path() or policy.parent == shipped_root()
    variant = re.fullmatch(rf"{re.escape(preset)}-([a-z0-9]+)-{re.escape(algo)}", policy.name) if shipped else None
    return f"{preset} {variant.group(1)} ({algo})" if variant else f"{preset} ({algo})"


def _unique_labels(views: list[ResultView]) -> None:
    seen: dict[str, int] = {}
    for view in views:
        count = seen.get(view.label, 0)
        seen[view.label] = count + 1
        if count:
            view.label = f"{view.label} #{count + 1}"


def _slug(label: str) -> str:
    return "".join(c if c.isalnum() else "-" for c in label).strip("-").lower()


def pca_rows(views: list[ResultView]) -> tuple[list[str], list[list[str]]]:
    header = ["", "left PV1", "left PV2", "left PV3", "right PV1", "right PV2", "right PV3", "PV1 asymmetry L−R"]
    rows = []
    for view in views:
        legs = view.report.legs
        rows.append([view.label, *(_pct(v) for leg in ("left", "right") for v in (legs[leg].pv or [None] * 3)),
                     _num(view.report.symmetry.pv1_diff, 1)])
    for key in ("proposed", "comparative", "human_hard", "human_soft"):
        pv = PAPER_PV[key]
        rows.append([PAPER_LABELS[key], *(f"{v:.1f}" for leg in ("left", "right") for v in pv[leg]),
                     f"{abs(pv['left'][0] - pv['right'][0]):.1f}"])
    for name in ("walk1", "walk2"):
        pv = human_reference_pv(name)
        rows.append([f"Human, bundled trial {name} (whole trial)", *(f"{v:.1f}" for leg in ("left", "right") for v in pv[leg]),
                     f"{abs(pv['left'][0] - pv['right'][0]):.1f}"])
    return header, rows


# (label, getter, digits, better): better = "high", "low", a target number, or None.
Metric = tuple[str, Callable[[GaitReport], Any], int, Any, float]


def _leg(key: str, leg: str, index: int | None = None):
    def get(report: GaitReport) -> Any:
        value = getattr(report.legs[leg], key)
        return value[index] if index is not None and isinstance(value, list) else value

    return get


def _leg_segment(key: str, leg: str, segment: str):
    def get(report: GaitReport) -> Any:
        return (getattr(report.legs[leg], key) or {}).get(segment)

    return get


def _falls(report: GaitReport) -> int | None:
    if report.falls is not None:
        return report.falls
    return None if report.fell is None else int(bool(report.fell))


# Targets of the human reference (SPEC 2.6): r 1 and RMS 0 against it; knee peak about 60 deg
# (Perry & Burnfield 2010), at loading about 15; torso upright.
KINEMATIC_METRICS: list[Metric] = [
    *((f"{segment} waveform RMS, {leg} (deg)", _leg_segment("waveform_rms_deg", leg, segment), 1, "low", 2.0)
      for segment in SEGMENT_NAMES for leg in ("left", "right")),
    *((f"{segment} waveform r, {leg}", _leg_segment("waveform_r", leg, segment), 2, "high", 0.05)
      for segment in SEGMENT_NAMES for leg in ("left", "right")),
    *((f"knee peak, {leg} (deg)", _leg("knee_peak_deg", leg), 0, 60.0, 5.0) for leg in ("left", "right")),
    *((f"knee at loading, {leg} (deg)", _leg("knee_loading_deg", leg), 0, 15.0, 3.0) for leg in ("left", "right")),
    *((f"ankle at toe off, {leg} (deg)", _leg("ankle_toe_off_deg", leg), 0, None, 0.0) for leg in ("left", "right")),
    *((f"hip range, {leg} (deg)", _leg("hip_range_deg", leg), 0, None, 0.0) for leg in ("left", "right")),
    *((f"u3 angle from human, {leg} (deg)", _leg("u3_reference_angle_deg", leg), 1, "low", 2.0)
      for leg in ("left", "right")),
    ("torso pitch mean (deg, + forward)", lambda g: g.torso_pitch_mean_deg, 1, 0.0, 3.0),
    ("torso pitch range (deg)", lambda g: g.torso_pitch_range_deg, 1, "low", 3.0),
]

METRICS: list[Metric] = [
    ("physics engine", lambda g: g.engine or ("motion capture" if g.kind == "markers" else None),
     0, None, 0.0),
    ("heel-strike ratio, left", _leg("heel_strike_ratio", "left"), 2, "high", 0.1),
    ("heel-strike ratio, right", _leg("heel_strike_ratio", "right"), 2, "high", 0.1),
    ("toe-off ratio, left", _leg("toe_off_ratio", "left"), 2, "high", 0.1),
    ("toe-off ratio, right", _leg("toe_off_ratio", "right"), 2, "high", 0.1),
    ("flat-foot ratio, left", _leg("flat_foot_ratio", "left"), 2, "low", 0.1),
    ("flat-foot ratio, right", _leg("flat_foot_ratio", "right"), 2, "low", 0.1),
    ("PV3 %, left", _leg("pv", "left", 2), 2, "low", 0.5),
    ("PV3 %, right", _leg("pv", "right", 2), 2, "low", 0.5),
    ("PV1 asymmetry, left − right (points)", lambda g: g.symmetry.pv1_diff, 1, "low", 2.0),
    ("eps, left (deg²)", _leg("eps_mean", "left"), 1, "low", 5.0),
    ("eps, right (deg²)", _leg("eps_mean", "right"), 1, "low", 5.0),
    ("heel-strike spread, left (deg)", _leg("hs_spread_deg", "left"), 1, "low", 2.0),
    ("heel-strike spread, right (deg)", _leg("hs_spread_deg", "right"), 1, "low", 2.0),
    ("toe-off spread, left (deg)", _leg("to_spread_deg", "left"), 1, "low", 2.0),
    ("toe-off spread, right (deg)", _leg("to_spread_deg", "right"), 1, "low", 2.0),
    ("cycles, left", _leg("cycles", "left"), 1, None, 0.0),
    ("cycles, right", _leg("cycles", "right"), 1, None, 0.0),
    ("speed (m/s)", lambda g: g.speed_mps, 2, 1.3, 0.1),
    ("distance (m)", lambda g: g.distance_m, 2, None, 0.0),
    ("steps per episode", lambda g: g.steps, 0, None, 0.0),
    ("falls", _falls, 0, "low", 0.5),
    ("cadence (steps/min)", lambda g: g.cadence_spm, 1, 110.0, 10.0),
    ("step length (m)", lambda g: g.step_length_m, 3, None, 0.0),
    ("duty factor", lambda g: g.duty_factor, 2, 0.6, 0.05),
    ("step time ratio L/R", lambda g: g.symmetry.step_time_ratio, 3, 1.0, 0.05),
    ("step length ratio L/R", lambda g: g.symmetry.step_length_ratio, 3, 1.0, 0.05),
    ("cost of transport", lambda g: g.cost_of_transport, 3, "low", 0.1),
    *KINEMATIC_METRICS,
]


def metric_rows(views: list[ResultView]) -> list[tuple[str, list[str], int | None]]:
    """(label, cells, index of the better input or None) per measure; a winner only where it matters."""
    rows = []
    for label, get, digits, better, threshold in METRICS:
        values = [_safe(get, v.report) for v in views]
        # A count per episode has no spread worth showing (the spread of "fell" is not one of falls).
        spreads = [_safe(get, v.report.spread) if v.report.spread is not None and get is not _falls else None
                   for v in views]
        cells = [_num(value, digits) + (f" ± {_num(s, digits)}" if isinstance(s, (int, float)) and s else "")
                 for value, s in zip(values, spreads)]
        rows.append((label, cells, _winner(values, better, threshold)))
    return rows


def _safe(get, report: GaitReport):
    try:
        return get(report)
    except (KeyError, TypeError, IndexError, AttributeError):
        return None


def _winner(values: list, better, threshold: float) -> int | None:
    numbers = [(i, float(v)) for i, v in enumerate(values) if isinstance(v, (int, float))]
    if len(numbers) < 2 or better is None:
        return None
    if better == "high":
        scored = [(v, i) for i, v in numbers]
    elif better == "low":
        scored = [(-v, i) for i, v in numbers]
    else:
        scored = [(-abs(v - better), i) for i, v in numbers]
    scored.sort(reverse=True)
    best, second = scored[0], scored[1]
    raw = dict(numbers)
    return best[1] if abs(raw[best[1]] - raw[second[1]]) > threshold else None


def _num(value, digits: int) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return str(value).lower()
    return f"{value:.{digits}f}"


def _pct(value) -> str:
    return "n/a" if value is None else f"{value:.1f}"


# -- HTML ----------------------------------------------------------------------------------

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;max-width:1180px;margin:2em auto;padding:0 1em;color:#222}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:1em 0;font-size:.92em}th,td{border:1px solid #ddd;padding:.3em .6em;text-align:right}
th:first-child,td:first-child{text-align:left}thead th{background:#f3f3f3}tr.reference td{color:#666;background:#fafafa}
td.better{background:#d9f2d9;font-weight:600}figure{margin:1.5em 0}figure img{max-width:100%;border:1px solid #eee}
figcaption{color:#555;font-size:.9em}.note{color:#666;font-size:.9em}footer{margin-top:3em;color:#666;font-size:.85em}
"""

_CHECK_SCRIPT = """
window.addEventListener('load', function () {
  var images = Array.prototype.slice.call(document.images);
  var ok = images.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  document.body.setAttribute('data-images-loaded', ok + '/' + images.length);
});
"""


def _table_html(header: list[str], rows: list[list[str]], classes: list[str] | None = None,
                better: list[int | None] | None = None) -> str:
    out = ["<table><thead><tr>", *(f"<th>{html.escape(h)}</th>" for h in header), "</tr></thead><tbody>"]
    for r, row in enumerate(rows):
        cls = f' class="{classes[r]}"' if classes and classes[r] else ""
        out.append(f"<tr{cls}>")
        for c, cell in enumerate(row):
            mark = ' class="better"' if better and better[r] is not None and c - 1 == better[r] else ""
            out.append(f"<td{mark}>{html.escape(str(cell))}</td>")
        out.append("</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def render_html(views: list[ResultView], curves: Path | None = None) -> str:
    title = "planargait report: " + ", ".join(v.label for v in views)
    parts = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>{html.escape(title)}</title>",
             f"<style>{_CSS}</style><script>{_CHECK_SCRIPT}</script></head><body>",
             f"<h1>{html.escape(title)}</h1>",
             f"<p class='note'>Generated {time.strftime('%Y-%m-%d %H:%M')} by planargait {__version__}. "
             "Sources: " + "; ".join(html.escape(str(v.path)) for v in views) + "</p>"]
    parts.append("<h2 id='pca'>Planar covariation: PCA contributions (%)</h2>")
    header, rows = pca_rows(views)
    classes = [""] * len(views) + ["reference"] * (len(rows) - len(views))
    parts.append(_table_html(header, rows, classes))
    parts.append("<p class='note'>PV1-PV3: eigenvalues of the covariance of the thigh, shank and foot elevation "
                 "angles over complete gait cycles, in % of their sum; PV3 near 0 means the loop lies on a plane. "
                 "Reference rows: Yamano et al. 2024 (Tables 1, 5, 6) and the bundled human trials.</p>")
    rows3 = metric_rows(views)
    heading = "Comparison" if len(views) > 1 else "Gait report"
    parts.append(f"<h2 id='gait'>{heading}</h2>")
    if len(views) > 1:
        parts.append("<p class='note'>Highlighted: the more human-like value where the inputs differ by more than "
                     "a meaningful margin (higher heel-strike and toe-off ratios, lower PV3 and asymmetry, speed "
                     "near 1.3 m/s, duty factor near 0.6, fewer falls).</p>")
    parts.append(_table_html(["measure", *(v.label for v in views)], [[label, *cells] for label, cells, _ in rows3],
                             better=[b for _, _, b in rows3]))
    for view in views:
        notes = view.report.notes or []
        if notes:
            parts.append(f"<p class='note'><b>{html.escape(view.label)}</b>: " + "; ".join(html.escape(n) for n in notes) + "</p>")
    if curves is not None:
        data = base64.b64encode(curves.read_bytes()).decode()
        parts.append("<h2 id='learning'>Learning curves across runs</h2>")
        parts.append(f"<figure id='learning-curves-comparison'><img alt='learning curves of every run' "
                     f"src='data:image/png;base64,{data}'><figcaption>Steps and return per episode and policy loss; "
                     "several seeds of one condition as mean and spread (paper Figs. 8 and 9).</figcaption></figure>")
    parts.append("<h2 id='figures'>Figures</h2>")
    for view in views:
        if len(views) > 1:
            parts.append(f"<h3>{html.escape(view.label)}</h3>")
        for name, png in _ordered(view.figures):
            data = base64.b64encode(png.read_bytes()).decode()
            caption = FIGURE_TITLES.get(name, name.replace("_", " "))
            parts.append(f"<figure id='{_slug(view.label)}-{name}'><img alt='{html.escape(caption)}' "
                         f"src='data:image/png;base64,{data}'><figcaption>{html.escape(caption)}</figcaption></figure>")
    parts.append(f"<footer>{html.escape(HUMAN_ATTRIBUTION)}. Reference: Yamano, Kurokawa, Sakai, Hashimoto, "
                 "Machines 2024, 12(2), 92.</footer></body></html>")
    return "\n".join(parts)


def _ordered(figures: dict[str, Path]) -> list[tuple[str, Path]]:
    order = list(FIGURE_TITLES)
    return sorted(figures.items(), key=lambda item: (order.index(item[0]) if item[0] in order else len(order), item[0]))


# -- Markdown --------------------------------------------------------------------------------


def _table_md(header: list[str], rows: list[list[str]], better: list[int | None] | None = None) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for r, row in enumerate(rows):
        cells = [f"**{cell}**" if better and better[r] is not None and c - 1 == better[r] else str(cell)
                 for c, cell in enumerate(row)]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def render_markdown(views: list[ResultView], curves: Path | None = None) -> str:
    title = "planargait report: " + ", ".join(v.label for v in views)
    parts = [f"# {title}", "", f"Generated {time.strftime('%Y-%m-%d %H:%M')} by planargait {__version__}.", "",
             "## Planar covariation: PCA contributions (%)", ""]
    header, rows = pca_rows(views)
    parts += [_table_md(header, rows), ""]
    rows3 = metric_rows(views)
    parts += ["## Comparison" if len(views) > 1 else "## Gait report", ""]
    if len(views) > 1:
        parts += ["Bold: the more human-like value where the inputs differ by more than a meaningful margin.", ""]
    parts += [_table_md(["measure", *(v.label for v in views)], [[label, *cells] for label, cells, _ in rows3],
                        [b for _, _, b in rows3]), ""]
    if curves is not None:
        parts += ["## Learning curves across runs", "", f"![learning curves of every run](figures/{curves.name})", ""]
    parts += ["## Figures", ""]
    for view in views:
        if len(views) > 1:
            parts += [f"### {view.label}", ""]
        for name, png in _ordered(view.figures):
            parts += [f"![{FIGURE_TITLES.get(name, name)}](figures/{_slug(view.label)}/{png.name})", ""]
    parts += ["---", "", f"{HUMAN_ATTRIBUTION}. Reference: Yamano et al., Machines 2024, 12(2), 92.", ""]
    return "\n".join(parts)
