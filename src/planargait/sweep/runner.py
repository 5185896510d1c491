"""``planargait sweep``: every trial of a sweep file trains, evaluates and records its gait report, on Ray Tune.

Ray starts locally (``ray.init(num_cpus=N)``) unless an address is given, in
which case the same sweep runs on that cluster. Each trial gets one CPU and one
torch thread by default. Results are rewritten as trials finish; a killed sweep
restarted with ``--resume`` keeps its finished and failed trials and reruns only
the unfinished ones (an unfinished trial continues from its run's checkpoint);
``retry_failed`` reruns the failed ones too, from their checkpoints (a worker lost
to the machine, not to the trial's settings).

A resume reads only data: ``sweep.json``, each finished trial's
``trial_result.json``, ``results.csv`` and the runs' data-only checkpoints. Tune's
own experiment state (pickles) is never restored; the unfinished trials run as a
new Tune experiment beside the first.
"""

from __future__ import annotations

import json
import os
import socket
import time
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Any
from urllib.parse import urlparse

from planargait.errors import InputError
from planargait.evaluate.records import is_recorded, record_name
from planargait.layout import RunLayout
from planargait.learn.runs import RunDir
from planargait.sweep.results import flatten_gait, write_results
from planargait.sweep.spec import SweepSpec

TUNE_NAME = "tune"
SPEC_FILE = "sweep.json"
TRIAL_RESULT = "trial_result.json"
RAY_INSTALL_HINT = "Ray is not installed; install it with: pip install 'planargait[ray]'"


def require_ray():
    try:
        import ray
        from ray import tune
    except ImportError:
        raise InputError(RAY_INSTALL_HINT) from None
    return ray, tune


@dataclass
class SweepResult:
    out: Path
    rows: list[dict[str, Any]]
    trial_ids: list[str] = field(default_factory=list)

    @property
    def failed(self) -> list[dict[str, Any]]:
        return [r for r in self.rows if r["status"] == "failed"]

    @property
    def unfinished(self) -> list[str]:
        """The trials that a stopped sweep left to ``--resume``."""
        return [trial_id for trial_id in self.trial_ids if trial_id not in {r["trial_id"] for r in self.rows}]


def run_trial(tune_config: dict[str, Any]) -> dict[str, Any]:
    """Train, evaluate and report one trial (runs in a Ray worker)."""
    import torch

    from planargait.pipelines import evaluate
    from planargait.learn.config import config_from_dict
    from planargait.learn.trainer import train

    trial = tune_config["trial"]
    config = config_from_dict(trial["config"], source=f"trial {trial['id']}")
    torch.set_num_threads(config.torch_threads)
    if trial.get("fail"):
        raise RuntimeError(f"trial {trial['id']} was told to fail (test hook)")
    run_dir = Path(trial["run_dir"])
    done = run_dir / TRIAL_RESULT
    if done.is_file():
        # Finished before the sweep was killed (Tune's own state may lag behind):
        # report the stored result instead of training again.
        return json.loads(done.read_text())
    run = RunDir(run_dir)
    if trial.get("recipe"):
        from planargait.pipelines.recipe import recipe_from_plan, train_recipe

        recipe = train_recipe(recipe_from_plan(trial["recipe"]), run_dir)
        if not recipe.finished:
            raise RuntimeError(f"trial {trial['id']} stopped by {recipe.stopped_by}; --resume goes on with it")
        result = SimpleNamespace(counters={"env_steps": _recipe_env_steps(run_dir)})
    elif run.is_run() and run.checkpoints():
        result = train(config, resume=run_dir)
    else:
        if run_dir.exists():
            import shutil

            shutil.rmtree(run_dir)  # a trial killed before its first checkpoint starts again
        result = train(config, out=run_dir)
    evaluation_dir = RunLayout(run_dir).evaluation.path
    evaluation = evaluate(run_dir, out=evaluation_dir, episodes=trial["episodes"], seed=trial["eval_seed"],
                          figures=False)
    if trial.get("record"):
        from planargait.evaluate.records import write_record

        write_record(run_dir, Path(trial["record"]), evaluation_dir)
    metrics = flatten_gait(evaluation.summary)
    metrics.update(status="ok", trial_id=trial["id"], run_dir=str(run_dir), error="",
                   train_env_steps=result.counters["env_steps"])
    from planargait.atomic import atomic_write_text

    atomic_write_text(done, json.dumps(metrics, allow_nan=True) + "\n")
    return metrics


def _recipe_env_steps(run_dir: Path) -> int:
    """A recipe's env steps: the sum of its stages' (each one's newest checkpoint), and of its alternatives'."""
    from planargait.layout import checkpoint_step

    layout = RunLayout(run_dir)
    stages = [RunDir(stage).checkpoints() for stage in sorted(layout.stages.glob("*"))]
    return (sum(checkpoint_step(found[-1]) for found in stages if found)
            + sum(_recipe_env_steps(alternative) for alternative in sorted(layout.alternatives.glob("*"))))


def connect(address: str | None, cpus: int | None):
    """Start local Ray, or connect to the cluster at ``address`` (``auto`` or ``ray://HOST:PORT``)."""
    ray, _ = require_ray()
    if address is None:
        # Ray runs its workers at nice 15 by default: any other load on the machine
        # (a training run, a test suite) would then starve the sweep's trials.
        ray.init(num_cpus=cpus or os.cpu_count(), include_dashboard=False, log_to_driver=False,
                 configure_logging=False, ignore_reinit_error=True, _system_config={"worker_niceness": 0})
        return ray
    if address != "auto":
        _check_reachable(address)
    try:
        ray.init(address=address, log_to_driver=False, configure_logging=False, ignore_reinit_error=True)
    except (ConnectionError, RuntimeError, TimeoutError) as error:
        raise InputError(f"cannot connect to the Ray cluster at {address!r} ({str(error).splitlines()[0]}); "
                         "start it with 'ray start --head' or check the address") from None
    return ray


def _check_reachable(address: str, timeout_s: float = 5.0) -> None:
    parsed = urlparse(address if "://" in address else f"ray://{address}")
    if not parsed.hostname or not parsed.port:
        raise InputError(f"--address {address!r} is not auto or HOST:PORT (e.g. ray://10.0.0.5:10001)")
    try:
        with socket.create_connection((parsed.hostname, parsed.port), timeout=timeout_s):
            pass
    except OSError as error:
        raise InputError(f"cannot reach the Ray cluster at {parsed.hostname}:{parsed.port} "
                         f"({error.strerror or error}); check the address and that the cluster is running") from None


def run_sweep(spec: SweepSpec, out: str | Path, address: str | None = None, cpus: int | None = None,
              resume: bool = False, cpus_per_trial: float = 1.0, fail_trials: set[str] | None = None,
              records: str | Path | None = None, retry_failed: bool = False) -> SweepResult:
    """Run every trial of ``spec`` on Ray Tune; results land in ``out`` as they finish.

    With a ``[records]`` prefix in the sweep file and a ``records`` folder, every trial
    writes its record there when it finishes, and a trial whose record is already
    there (committed by an earlier sweep, on any machine) is not run again."""
    ray, tune = require_ray()
    out = Path(out).resolve()
    if resume and not (out / SPEC_FILE).is_file():
        raise InputError(f"--resume {out}: no sweep was started there; run it without --resume first")
    if not resume and ((out / SPEC_FILE).exists() or (out / TUNE_NAME).exists()):
        raise InputError(f"{out} already holds a sweep; continue it with --resume or pick another --out")
    record_root = Path(records).resolve() if records is not None and spec.records_prefix else None
    trials = [
        {"id": t.trial_id, "config": t.config.to_dict(), "run_dir": str(out / "trials" / t.trial_id),
         "episodes": spec.eval_episodes, "eval_seed": spec.eval_seed,
         "fail": bool(fail_trials and t.trial_id in fail_trials), "params": t.params,
         "record": str(record_root / record_name(spec.records_prefix, t.trial_id)) if record_root else "",
         "recipe": t.recipe}
        for t in spec.trials
    ]
    if retry_failed and not resume:
        raise InputError("--retry-failed continues a sweep: give --resume as well")
    rows: dict[str, dict[str, Any]] = _stored_rows(out, spec, trials, retry_failed) if resume else {}
    for trial in trials:
        if trial["id"] not in rows and trial["record"] and is_recorded(Path(trial["record"])):
            summary = json.loads(RunLayout(Path(trial["record"])).evaluation.gait.read_text())
            metrics = flatten_gait(summary)
            metrics.update(status="recorded", trial_id=trial["id"], run_dir=trial["record"], error="")
            _record(rows, spec, trial, metrics, None)
    pending = [t for t in trials if t["id"] not in rows]
    for trial in pending:  # a run folder of planargait < 0.2 is refused here, not deleted or unpickled
        run = RunDir(trial["run_dir"])
        if not run.checkpoints():
            run.refuse_legacy()
    if pending:
        connect(address, cpus)  # an unreachable cluster fails here, before anything is written
    out.mkdir(parents=True, exist_ok=True)
    _save_spec(out, spec)
    recorder = _make_callback(out, spec, rows)
    try:
        if pending:
            name = TUNE_NAME if not resume else f"{TUNE_NAME}-resume-{time.strftime('%Y%m%d-%H%M%S')}"
            tuner = tune.Tuner(
                tune.with_resources(run_trial, {"cpu": cpus_per_trial}),
                param_space={"trial": tune.grid_search(pending)},
                tune_config=tune.TuneConfig(max_concurrent_trials=None, reuse_actors=False),
                run_config=tune.RunConfig(name=name, storage_path=str(out), verbose=0,
                                          failure_config=tune.FailureConfig(max_failures=0, fail_fast=False),
                                          callbacks=[recorder]),
            )
            _record_fit_results(rows, spec, tuner.fit())
        write_results(out, spec.swept, list(rows.values()))
    finally:
        ray.shutdown()
    return SweepResult(out, list(rows.values()), [t["id"] for t in trials])


def _stored_rows(out: Path, spec: SweepSpec, trials: list[dict[str, Any]],
                 retry_failed: bool = False) -> dict[str, dict[str, Any]]:
    """The rows of the trials that a stopped sweep finished (and failed, unless ``retry_failed``), from its
    data files only."""
    import csv

    try:
        stored = json.loads((out / SPEC_FILE).read_text())
        stored_ids = [t["id"] for t in stored["trials"]]
    except (ValueError, KeyError, TypeError, OSError):
        raise InputError(f"--resume {out}: {SPEC_FILE} is damaged; start the sweep again in a new --out") from None
    if stored_ids != [t["id"] for t in trials]:
        raise InputError(f"--resume {out}: the sweep there has other trials than {spec.source}; "
                         "resume it with the sweep file (and --smoke setting) it was started with")
    rows: dict[str, dict[str, Any]] = {}
    for trial in trials:
        done = Path(trial["run_dir"]) / TRIAL_RESULT
        if done.is_file():
            try:
                _record(rows, spec, trial, json.loads(done.read_text()), None)
            except ValueError:
                pass  # a damaged result: the trial runs again
    results = out / "results.csv"
    if results.is_file() and not retry_failed:
        with open(results, newline="") as handle:
            for row in csv.DictReader(handle):
                if row.get("status") == "failed" and row.get("trial_id") in stored_ids and row["trial_id"] not in rows:
                    rows[row["trial_id"]] = dict(row)
    return rows


def _save_spec(out: Path, spec: SweepSpec) -> None:
    from planargait.atomic import atomic_write_text

    data = {"name": spec.name, "source": str(spec.source), "swept": spec.swept,
            "trials": [{"id": t.trial_id, "params": t.params} for t in spec.trials],
            "evaluate": {"episodes": spec.eval_episodes, "seed": spec.eval_seed},
            "written": time.strftime("%Y-%m-%d %H:%M:%S")}
    atomic_write_text(out / SPEC_FILE, json.dumps(data, indent=2) + "\n")


def _record_fit_results(rows: dict, spec: SweepSpec, results) -> None:
    """Record what Tune's fit gave back. A stopped sweep (SIGINT) also gives back the trials that never
    started (no config) and those it stopped mid-run (no error and no final result): they are left out,
    so that ``--resume`` runs them, rather than being recorded as failures."""
    for result in results:
        trial = (result.config or {}).get("trial")
        if trial is None:
            continue
        finished = bool(result.metrics) and result.metrics.get("status") in ("ok", "recorded")
        if result.error is None and not finished:
            continue
        _record(rows, spec, trial, result.metrics, result.error)


def _record(rows: dict, spec: SweepSpec, trial: dict[str, Any], metrics: dict[str, Any] | None, error) -> None:
    row: dict[str, Any] = {}
    if error is None and metrics and metrics.get("status") in ("ok", "recorded"):
        row.update({k: v for k, v in metrics.items() if k not in ("config",)})
    else:
        row["status"] = "failed"
        row["error"] = _error_line(error)
    # Tune adds its own trial_id to the metrics; ours names the settings.
    row.update(trial.get("params", {}), trial_id=trial["id"], run_dir=row.get("run_dir") or trial["run_dir"])
    rows[trial["id"]] = row


def _error_line(error) -> str:
    if error is None:
        return "trial did not finish"
    text = str(error).strip().splitlines()
    last = [line for line in text if line.strip()]
    return (last[-1] if last else type(error).__name__)[:300]


def _make_callback(out: Path, spec: SweepSpec, rows: dict):
    """A Tune callback that rewrites the results each time a trial completes or fails."""
    from ray import tune

    class ResultsCallback(tune.Callback):
        def _write(self, trials) -> None:
            for trial in trials:
                status = getattr(trial, "status", "")
                if status == "TERMINATED":
                    _record(rows, spec, trial.config["trial"], trial.last_result, None)
                elif status == "ERROR":
                    _record(rows, spec, trial.config["trial"], None, _trial_error(trial))
            write_results(out, spec.swept, list(rows.values()))

        def on_trial_complete(self, iteration, trials, trial, **info):
            self._write(trials)

        def on_trial_error(self, iteration, trials, trial, **info):
            self._write(trials)

    return ResultsCallback()


def _trial_error(trial) -> str:
    path = getattr(trial, "error_file", None)
    if path and Path(path).is_file():
        return Path(path).read_text()
    return "trial failed"
