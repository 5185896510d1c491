"""The ``planargait`` command line.

Every command turns bad input into one line on stderr and exit code 2; no
traceback, no partial output.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from planargait import __version__
from planargait.errors import InputError, PlanarGaitError
from planargait.gait.angles import SEGMENT_NAMES
from planargait.gait.reference import PAPER_PV, human_reference_pv
from planargait.gait.report import CYCLE_BASES, GaitReport

app = typer.Typer(
    help="Human-like bipedal gait from planar covariation: analyse gaits, train and evaluate walkers.",
    add_completion=False,
    pretty_exceptions_enable=False,
    no_args_is_help=True,
)
console = Console()
# Typer ships its own copy of click; reach its UsageError through a public name.
_UsageError = next(c for c in typer.BadParameter.__mro__ if c.__name__ == "UsageError")


def _version(value: bool) -> None:
    if value:
        console.print(f"planargait {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True, help="Print the version.")] = False,
) -> None:
    """Human-like bipedal gait from planar covariation."""


def _parse_markers(items: list[str]) -> dict[str, str]:
    mapping = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise InputError(f"--marker {item!r} is not KEY=NAME; for example --marker left.toe=L.MT2")
        mapping[key.strip()] = value.strip()
    return mapping


@app.command()
def analyze(
    path: Annotated[str, typer.Argument(help="A .trc or .c3d marker file, a trajectory.npz, or human:walk1 / human:walk2 (bundled).")],
    out: Annotated[Path | None, typer.Option("--out", help="Output folder (default: ./<file stem>_gait).")] = None,
    marker: Annotated[list[str], typer.Option("--marker", help="Marker mapping KEY=NAME, KEY one of left.hip, left.knee, left.ankle, left.heel, left.toe (same for right), sacrum (NAME[,NAME]), trunk (the marker above the sacrum for torso pitch; default C7). Repeatable.")] = [],  # noqa: B006
    up_axis: Annotated[str, typer.Option(help="Vertical axis of a marker file: auto (.trc: Y, as OpenSim writes; .c3d: Z, as most lab systems write), X, Y or Z.")] = "auto",
    forward_axis: Annotated[str, typer.Option(help="Walking direction of a marker file: auto, or +X, -Z, ...")] = "auto",
    max_gap: Annotated[int, typer.Option(help="Longest marker gap (frames) filled by linear interpolation.")] = 10,
    debounce: Annotated[int, typer.Option(help="Steps a contact change must hold to count (trajectory.npz; 1 = none).")] = 3,
    cycles: Annotated[str, typer.Option(help=f"Cycle basis: {', '.join(CYCLE_BASES)}.")] = "auto",
    whole: Annotated[bool, typer.Option("--whole", help="Analyse the whole record instead of complete gait cycles.")] = False,
    figures: Annotated[bool, typer.Option(help="Write figures (PNG and SVG).")] = True,
    human: Annotated[bool, typer.Option(help="Overlay the bundled human trial's curves on a simulated gait's cycle figure.")] = True,
) -> None:
    """Analyse a gait: planar covariation, gait events and the gait report.

    Writes gait.json, cycles.csv and figures (elevation-angle loop with its
    least-squares plane, angles over the gait cycle) and prints a table beside
    the human values of Yamano et al. (2024), Table 1.
    """
    from planargait.gait.markers import MarkerOptions
    from planargait.pipelines import analyze as run_analysis
    from planargait.pipelines import resolve_input

    if debounce < 1:
        raise InputError(f"--debounce must be >= 1 step, got {debounce}")
    if max_gap < 0:
        raise InputError(f"--max-gap must be >= 0 frames, got {max_gap}")
    options = MarkerOptions(_parse_markers(marker), up_axis, forward_axis, max_gap)
    out_dir = out or Path.cwd() / f"{resolve_input(path).stem}_gait"
    result = run_analysis(path, out_dir, options, debounce, "whole" if whole else cycles, figures, human_curves=human)
    print_report(result.report)
    console.print(f"wrote {len(result.files)} files to {out_dir}")


@app.command()
def demo(
    out: Annotated[Path, typer.Option("--out", help="Output folder.")] = Path("demo_out"),
    video: Annotated[bool, typer.Option(help="Write a video of the first walker (humanlike-kinematic if shipped, else humanlike, else proposed).")] = True,
) -> None:
    """The main job on an embedded default: the shipped walkers against the paper and human data.

    Evaluates the shipped walkers, one per method: humanlike-kinematic, humanlike,
    proposed and comparative (one episode each, every figure, a video of the first), analyses
    the bundled human trial,
    writes one report comparing them (demo_out/report/report.html) and prints the
    side-by-side table with the paper's values. Without shipped walkers it
    analyses the bundled human trials.
    """
    from planargait.pipelines import analyze as run_analysis
    from planargait.pipelines import run_demo

    result = run_demo(out, video=video, progress=lambda text: console.print(f"[dim]{text}[/dim]"))
    if not result.walkers:
        for name, cycles in (("walk1", "auto"), ("walk2", "whole")):
            analysis = run_analysis(f"human:{name}", out / name, cycles=cycles)
            console.rule(f"human trial {name}")
            print_report(analysis.report)
        console.print(f"no walkers are shipped in this install; wrote the human trials' reports to {out}")
        return
    print_comparison(result.folders)
    console.print(f"wrote the evaluations, figures{' and video' if video else ''} and the report to {out} "
                  f"(open {result.report})")


# The report's row labels, shortened so that the terminal tables fit 80 columns.
_SHORT_LABELS = {
    "Proposed method (paper Table 5)": "paper Table 5", "Comparative method (paper Table 6)": "paper Table 6",
    "Human, hard surface (paper Table 1)": "Table 1 hard", "Human, soft surface (paper Table 1)": "Table 1 soft",
    "Human, bundled trial walk1 (whole trial)": "walk1 whole", "Human, bundled trial walk2 (whole trial)": "walk2 whole",
    "PV1 asymmetry, left − right (points)": "ΔPV1 left − right",
    "torso pitch mean (deg, + forward)": "torso pitch (deg)",
    **{f"thigh waveform RMS, {leg} (deg)": f"thigh RMS {leg[0].upper()} (deg)" for leg in ("left", "right")},
    **{f"thigh waveform r, {leg}": f"thigh r {leg[0].upper()}" for leg in ("left", "right")},
    **{f"knee peak, {leg} (deg)": f"knee peak {leg[0].upper()} (deg)" for leg in ("left", "right")},
}


def print_comparison(folders: list[Path]) -> None:
    """Side-by-side table of the demo's walkers and the human trial, beside the paper's values."""
    from planargait.report.document import load_view, metric_rows, pca_rows

    views = [load_view(folder) for folder in folders]
    header, rows = pca_rows(views)
    header = ["", "L PV1", "L PV2", "L PV3", "R PV1", "R PV2", "R PV3", "ΔPV1"]
    rows = [[_SHORT_LABELS.get(row[0], row[0]), *row[1:]] for row in rows]
    table = Table(title="Planar covariation (PCA contributions, %)", title_justify="left")
    for column in header:
        table.add_column(column, justify="left" if not column else "right")
    for index, row in enumerate(rows):
        table.add_row(*row, style=None if index < len(views) else "dim")
    console.print(table)
    gait = Table(title="Gait", title_justify="left")
    gait.add_column("measure", no_wrap=True)  # 80 columns (a pipe, CI) must still show whole labels
    for view in views:
        gait.add_column(view.label, justify="right")
    keep = ("heel-strike ratio", "toe-off ratio", "flat-foot ratio", "PV1 asymmetry", "speed", "duty factor",
            "falls", "cadence", "cost of transport", "thigh waveform", "knee peak", "torso pitch mean")
    for label, cells, better in metric_rows(views):
        if label.startswith(keep):
            gait.add_row(_SHORT_LABELS.get(label, label), *[f"[bold green]{c}[/bold green]" if better == i else c for i, c in enumerate(cells)])
    console.print(gait)


def _settings_epilog() -> str:
    from planargait.learn.config import help_table

    lines = ["Every setting (TOML key for --config; dotted key for --set KEY=VALUE; default):", ""]
    lines += [f"  {key} = {default}: {text}" for key, default, text in help_table()]
    return "\n\n".join(lines)


@app.command(epilog=_settings_epilog())
def train(
    preset: Annotated[str | None, typer.Option(help="Reward preset: proposed, comparative, planar_deg, heel_bonus, pv3, humanlike.")] = None,
    algo: Annotated[str | None, typer.Option(help="Learner: reinforce (the paper), ppo, sac.")] = None,
    episodes: Annotated[int | None, typer.Option(help="REINFORCE budget in episodes.")] = None,
    steps: Annotated[int | None, typer.Option(help="PPO/SAC budget in environment steps.")] = None,
    seed: Annotated[int | None, typer.Option(help="Random seed.")] = None,
    envs: Annotated[int | None, typer.Option(help="Parallel environments.")] = None,
    out: Annotated[Path | None, typer.Option("--out", help="Run folder (default: runs/<preset>-<algo>-s<seed>-<time>).")] = None,
    config: Annotated[Path | None, typer.Option("--config", help="TOML file with any of the settings below.")] = None,
    set_: Annotated[list[str], typer.Option("--set", help="Override a setting: KEY=VALUE (dotted keys). Repeatable.")] = [],  # noqa: B006
    resume: Annotated[Path | None, typer.Option("--resume", help="Continue the run in this folder from its newest checkpoint.")] = None,
    paper_budget: Annotated[bool, typer.Option("--paper-budget", help="The paper's budget: 500,000 episodes (REINFORCE).")] = False,
    init_from: Annotated[str | None, typer.Option("--init-from", help="PPO/SAC warm start from a policy.safetensors, run folder or shipped walker name.")] = None,
    recipe: Annotated[Path | None, typer.Option("--recipe", help="Train in stages (recipes/*.toml), each from the one before; --seed and --set apply to every stage. The same command continues it.")] = None,
) -> None:
    """Train a walker: the paper's REINFORCE, or PPO/SAC from Stable-Baselines3.

    Writes a run folder (config.toml, metrics.csv, TensorBoard events,
    checkpoints/, policy.safetensors). Ctrl-C or SIGTERM writes a final checkpoint and
    exits cleanly; continue with --resume RUN_DIR. With --recipe, OUT holds each
    stage under stages/ and becomes the run of the chosen checkpoint when all are done.
    """
    from planargait.learn.config import PAPER_EPISODES, TrainConfig, apply_overrides, apply_values, load_config_file
    flags = {"preset": preset, "algo": algo, "episodes": episodes, "steps": steps, "seed": seed, "envs": envs,
             "init_from": init_from}
    if recipe is not None:
        _train_recipe(recipe, out, {name: value for name, value in flags.items() if value is not None}, set_,
                      config=config, resume=resume, paper_budget=paper_budget)
        return
    if resume is not None:
        from planargait.learn.runs import RunDir

        settings = RunDir(resume).load_config()
        if config is not None:
            raise InputError("--config cannot be combined with --resume; the run keeps its config.toml")
    else:
        settings = load_config_file(config) if config is not None else TrainConfig()
    apply_values(settings, {name: value for name, value in flags.items() if value is not None}, "the command line")
    if paper_budget:
        settings.episodes = PAPER_EPISODES
    settings = apply_overrides(settings, set_)
    from planargait.learn.trainer import train as run_training  # torch, once the settings are known good

    result = run_training(settings, out=out, resume=resume)
    done = result.counters["episodes"] if settings.algo == "reinforce" else result.counters["env_steps"]
    unit = "episodes" if settings.algo == "reinforce" else "steps"
    if result.stopped_by:
        console.print(f"stopped by {result.stopped_by} after {done} {unit}; checkpoint written. "
                      f"Continue with: planargait train --resume {result.run.path}")
    else:
        console.print(f"finished {done} {unit} in {result.wall_time_s:.0f} s; run folder {result.run.path}")


def _train_recipe(path: Path, out: Path | None, values: dict, overrides: list[str], config: Path | None,
                  resume: Path | None, paper_budget: bool) -> None:
    import time

    for given, flag in ((config, "--config"), (resume, "--resume"), (values.get("init_from"), "--init-from"),
                        (paper_budget or None, "--paper-budget")):
        if given is not None:
            raise InputError(f"--recipe cannot be combined with {flag}: the recipe names each stage's config; "
                             "run the same --recipe command with the same --out to continue it")
    from planargait.pipelines.recipe import load_recipe, train_recipe

    plan = load_recipe(path, overrides, values)
    out = out or Path("runs") / f"{path.stem}-s{plan.last_config.seed}-{time.strftime('%Y%m%d-%H%M%S')}"
    result = train_recipe(plan, out)
    if result.finished:
        console.print(f"recipe {path} finished; run folder {result.run} (its stages under it)")
    else:
        console.print(f"stopped by {result.stopped_by} in stage {result.stages_trained[-1]}; checkpoint written. "
                      f"Continue with the same command (--out {result.run})")


@app.command()
def evaluate(
    policy: Annotated[str, typer.Argument(help="A run folder (its policy, or its newest checkpoint while it trains), a policy.safetensors, a checkpoint, or a shipped walker's name.")],
    episodes: Annotated[int, typer.Option(help="Episodes, reset seeds SEED, SEED+1, ...")] = 5,
    seed: Annotated[int, typer.Option(help="First reset seed.")] = 0,
    preset: Annotated[str | None, typer.Option(help="Reward preset to evaluate under (default: the training preset).")] = None,
    backend: Annotated[str | None, typer.Option(help="Physics engine to evaluate on: pybullet or mujoco (default: the training one).")] = None,
    video: Annotated[bool, typer.Option("--video", help="Also write video.gif (and video.mp4) of the featured episode.")] = False,
    figures: Annotated[bool, typer.Option(help="Write the figures.")] = True,
    human_loop: Annotated[bool, typer.Option("--human-loop", help="Draw the bundled human trial's loop in the elevation-angle figure.")] = False,
    out: Annotated[Path | None, typer.Option("--out", help="Output folder (default: RUN/evaluation or ./<policy>_evaluation).")] = None,
    set_: Annotated[list[str], typer.Option("--set", help="Evaluate in a changed world: env.KEY=VALUE or reward_weights.KEY=VALUE (e.g. env.ground_friction=0.5). Repeatable.")] = [],  # noqa: B006
) -> None:
    """Evaluate a trained walker: deterministic rollouts, gait reports and figures.

    Writes per episode a trajectory.npz and a gait.json, over all episodes a
    gait.json of means and spreads, episodes.csv, evaluation.json and figures/.
    """
    from planargait.pipelines import evaluate as run_evaluation

    result = run_evaluation(policy, out=out, episodes=episodes, seed=seed, preset=preset, backend=backend, video=video,
                            figures=figures, human_loop=human_loop, overrides=set_,
                            progress=lambda done, total: console.print(f"episode {done}/{total}", end="\r"))
    print_evaluation(result)
    console.print(f"wrote the evaluation to {result.out}")


@app.command()
def report(
    inputs: Annotated[list[Path], typer.Argument(help="Evaluation, run or analysis folders (two or more are compared).")],
    out: Annotated[Path, typer.Option("--out", help="Output folder for report.html, report.md and figures/.")] = Path("report"),
) -> None:
    """One self-contained HTML report (and a Markdown twin) of evaluations, runs or analyses."""
    from planargait.report.document import write_report

    files = write_report(inputs, out)
    console.print(f"wrote {', '.join(p.name for p in files)} to {out}")


@app.command()
def sweep(
    sweep_file: Annotated[Path, typer.Argument(help="Sweep TOML file (shipped: sweeps/paper.toml, sweeps/ablation.toml).")],
    address: Annotated[str | None, typer.Option(help="Ray cluster: auto or ray://HOST:PORT (default: a local Ray).")] = None,
    cpus: Annotated[int | None, typer.Option(help="CPUs of the local Ray (default: all).")] = None,
    out: Annotated[Path | None, typer.Option("--out", help="Output folder (default: sweeps_out/<name>).")] = None,
    resume: Annotated[bool, typer.Option("--resume", help="Continue a killed sweep: keep finished trials, rerun the rest.")] = False,
    retry_failed: Annotated[bool, typer.Option("--retry-failed", help="With --resume: rerun the failed trials too, each from its last checkpoint.")] = False,
    smoke: Annotated[bool, typer.Option("--smoke", help="The sweep file's \\[smoke] scale: the whole sweep in minutes.")] = False,
    cpus_per_trial: Annotated[float, typer.Option(help="CPUs reserved per trial.")] = 1.0,
    records: Annotated[Path, typer.Option("--records", help="Where trials write their records (sweep files with \\[records]); a trial recorded there is skipped.")] = Path("results/records"),
) -> None:
    """Run a sweep (seeds x reward variants x learners) on Ray Tune: train, evaluate, record each trial.

    Writes results.csv (one row per trial: swept fields, final return, gait
    metrics), summary.md and summary.png (mean and spread per condition) as
    trials finish, and every trial's run folder under trials/.
    """
    from planargait.sweep.runner import require_ray, run_sweep
    from planargait.sweep.spec import load_sweep

    require_ray()
    if cpus is not None and cpus < 1:
        raise InputError(f"--cpus must be >= 1, got {cpus}")
    if cpus_per_trial <= 0:
        raise InputError(f"--cpus-per-trial must be > 0, got {cpus_per_trial}")
    spec = load_sweep(sweep_file, smoke=smoke)
    target = out or Path("sweeps_out") / (spec.name + ("-smoke" if smoke else ""))
    console.print(f"sweep {spec.name}: {len(spec.trials)} trials over {', '.join(spec.swept) or 'nothing'}")
    result = run_sweep(spec, target, address=address, cpus=cpus, resume=resume, cpus_per_trial=cpus_per_trial,
                       records=records, retry_failed=retry_failed)
    failed = result.failed
    recorded = sum(1 for row in result.rows if row.get("status") == "recorded")
    console.print(f"{len(result.rows) - len(failed)} trials finished ({recorded} already recorded, not run again), "
                  f"{len(failed)} failed; results in {result.out}")
    for row in failed:
        console.print(f"[red]failed[/red] {row['trial_id']}: {row.get('error', '')}")
    if result.unfinished:
        console.print(f"[yellow]stopped[/yellow] before {len(result.unfinished)} trials finished; continue with "
                      f"--resume (a running trial goes on from its last checkpoint; add --retry-failed for one "
                      f"that the stop made fail)")
        raise typer.Exit(130)


@app.command()
def convert(
    old: Annotated[Path, typer.Argument(help="A policy.pt, a checkpoint ckpt_*.pt, or a run or shipped-walker folder of planargait < 0.2.")],
    new: Annotated[Path, typer.Argument(help="Where the converted file (policy.safetensors, a checkpoint) or folder goes; must not exist.")],
    trust_pickle: Annotated[bool, typer.Option("--trust-pickle", help="Unpickle OLD, which runs any code it holds: only for a file from a source you trust.")] = False,
) -> None:
    """Convert pickled policy and checkpoint files of planargait < 0.2 into data-only safetensors files.

    Every loader refuses the old files, since unpickling runs code; this command
    reads them only with --trust-pickle. A folder is copied whole, its policy.pt
    and checkpoints/ckpt_*.pt converted.
    """
    from planargait.learn.legacy import convert as run_conversion

    files = run_conversion(old, new, trust_pickle=trust_pickle)
    console.print(f"converted {old} into {new} ({len(files)} file{'s' if len(files) != 1 else ''})", soft_wrap=True)


def print_evaluation(result) -> None:
    from planargait.report.document import ResultView, metric_rows

    label = f"{result.config.preset} ({result.policy.algo})"
    table = Table(title=f"Evaluation of {result.policy.source} on {result.config.env.backend}: "
                        f"{len(result.episodes)} episodes, mean ± sd",
                  title_justify="left")
    table.add_column("measure")
    table.add_column(label, justify="right")
    for name, cells, _ in metric_rows([ResultView(label, result.out, GaitReport.from_dict(result.summary))]):
        table.add_row(name, cells[0])
    console.print(table)


def print_report(report: GaitReport) -> None:
    """Per-leg planar covariation table beside the paper's human values, then whole-gait measures."""
    table = Table(
        title=f"Planar covariation: {report.source}",
        title_justify="left",
        caption="Human references: Yamano et al. 2024 Table 1 (hard, soft surface); bundled trials (whole trial).",
        caption_justify="left",
    )
    for column in ("", "PV1%", "PV2%", "PV3%", "u3t", "eps°²", "HS", "TO", "cyc"):
        table.add_column(column, justify="left" if not column else "right")
    for leg_name, leg in report.legs.items():
        table.add_row(
            leg_name if leg.cycle_basis == "heel_strike" else f"{leg_name} ({leg.cycle_basis})",
            *(_num(v, 1 if i < 2 else 2) for i, v in enumerate(leg.pv or [None] * 3)),
            _num(leg.u3t, 3),
            _num(leg.eps_mean, 1),
            str(leg.heel_strikes),
            str(leg.toe_offs),
            str(leg.cycles),
        )
    references = [(f"Table 1 {key[6:]}", PAPER_PV[key]["left"]) for key in ("human_hard", "human_soft")]
    for name in ("walk1", "walk2"):
        references += [(f"{name} {leg}", pv) for leg, pv in human_reference_pv(name).items()]
    for label, pv in references:
        cells = [f"{v:.1f}" if i < 2 else f"{v:.2f}" for i, v in enumerate(pv)]
        table.add_row(label, *cells, "", "", "", "", "", style="dim")
    console.print(table)
    gait = Table(show_header=False, box=None, padding=(0, 2))
    rows = [
        ("speed", _num(report.speed_mps, 2, " m/s")),
        ("distance", _num(report.distance_m, 2, " m")),
        ("cadence", _num(report.cadence_spm, 1, " steps/min")),
        ("step length", _num(report.step_length_m, 3, " m")),
        ("duty factor", _num(report.duty_factor, 2)),
        ("|PV1 L - PV1 R|", _num(report.symmetry.pv1_diff, 2, " points")),
        ("step time L/R", _num(report.symmetry.step_time_ratio, 3)),
        ("step length L/R", _num(report.symmetry.step_length_ratio, 3)),
        ("heel-strike ratio L/R", _pair(report, "heel_strike_ratio")),
        ("toe-off ratio L/R", _pair(report, "toe_off_ratio")),
        ("cost of transport", _num(report.cost_of_transport, 3)),
        ("fell", "unknown" if report.fell is None else str(report.fell).lower()),
    ]
    for label, value in rows:
        gait.add_row(label, value)
    console.print(gait)
    print_kinematics(report)
    for note in report.notes:
        console.print(f"[dim]note: {note}[/dim]")


def print_kinematics(report: GaitReport) -> None:
    """Per leg: waveform RMS and r against the human reference, and the joint measures beside the human's."""
    from planargait.gait.reference import human_kinematic_reference

    if report.kinematic_reference is None:
        return
    table = Table(title=f"Kinematics against {report.kinematic_reference}", title_justify="left",
                  caption="RMS (deg) and r of the cycle-mean elevation waveforms; knee flexion = thigh - shank; "
                          "ankle + = dorsiflexion; knee peak in human level walking 55-65 deg (Perry & Burnfield 2010).",
                  caption_justify="left")
    for column in ("", "thigh", "shank", "foot", "knee peak°", "knee load°", "ankle TO°", "hip range°", "u3 vs human°"):
        table.add_column(column, justify="left" if not column else "right")
    for leg_name, leg in report.legs.items():
        rms, r = leg.waveform_rms_deg or {}, leg.waveform_r or {}
        segments = [f"{_num(rms.get(s), 1)} / {_num(r.get(s), 2)}" if rms else "n/a" for s in SEGMENT_NAMES]
        table.add_row(leg_name, *segments, _num(leg.knee_peak_deg, 0), _num(leg.knee_loading_deg, 0),
                      _num(leg.ankle_toe_off_deg, 0), _num(leg.hip_range_deg, 0), _num(leg.u3_reference_angle_deg, 1))
    human = human_kinematic_reference().measures
    table.add_row("human", "", "", "", *(f"{human[k][0]:.0f}" for k in
                  ("knee_peak_deg", "knee_loading_deg", "ankle_toe_off_deg", "hip_range_deg")), "0", style="dim")
    console.print(table)
    if report.torso_pitch_mean_deg is not None:
        console.print(f"torso pitch  {report.torso_pitch_mean_deg:.1f} deg mean (+ forward), "
                      f"{report.torso_pitch_min_deg:.1f} to {report.torso_pitch_max_deg:.1f} deg")


def _num(value: float | None, digits: int, unit: str = "") -> str:
    return "n/a" if value is None else f"{value:.{digits}f}{unit}"


def _pair(report: GaitReport, key: str) -> str:
    return " / ".join(_num(getattr(report.legs[leg], key), 2) for leg in ("left", "right"))


def main(argv: list[str] | None = None) -> int:
    """Entry point: run the app, turning every input error into one line and exit code 2."""
    try:
        result = app(args=argv, prog_name="planargait", standalone_mode=False)
    except PlanarGaitError as error:
        _fail(str(error))
    except _UsageError as error:
        command = error.ctx.command_path if error.ctx else "planargait"
        if not error.format_message():  # no arguments: the help was printed
            sys.exit(2)
        _fail(f"{error.format_message()} (see '{command} --help')")
    except (KeyboardInterrupt, typer.Abort):
        _fail("interrupted", code=130)
    except OSError as error:
        where = f" {error.filename}" if error.filename else ""
        _fail(f"cannot write or read{where}: {error.strerror or error}; check the path, its permissions and free space")
    code = result if isinstance(result, int) else 0
    sys.exit(code)


def _fail(message: str, code: int = 2) -> None:
    print(f"planargait: error: {message}", file=sys.stderr)
    sys.exit(code)


if __name__ == "__main__":
    main()
