"""Train the paper's REINFORCE until it walks (issue 14): one run per preset at a time, side by side.

Each run trains configs/paper_reinforce.toml (``--resume`` when its folder exists, so
the script continues after any stop, and after ``scripts/resume_pack.py unpack``).
Every new checkpoint is evaluated on the validation reset seeds 100-104; a run stops
(SIGTERM: final checkpoint) when a checkpoint walks (5 of 5 episodes of 1000 steps, no
fall, 0.5 m/s or more each) or at 20M env steps, and that checkpoint is copied to
first-walker.safetensors. Then the next seed of that preset starts.

    nohup .venv/bin/python scripts/reinforce_until_walking.py --runs runs --seeds 0,1,2 [--presets comparative] &

Log: RUNS/rf_queue.log; per run walk-log.csv (env steps, checkpoint, 1000-step episodes,
walking episodes, mean speed) and DONE.
"""
import argparse
import csv
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
PY = str(Path(sys.executable).with_name("planargait"))
ENV = dict(os.environ)
BUDGET = 20_000_000
PRESETS = ["proposed", "comparative"]
RUNS = Path("runs")
SEEDS = [0, 1, 2]


def log(msg):
    with open(RUNS / "rf_queue.log", "a") as f:
        f.write(time.strftime("%H:%M:%S ") + msg + "\n")


def start(preset, seed):
    out = RUNS / f"rf-paper-{preset}-s{seed}"  # the names scripts/resume_pack.py packs
    if (out / "DONE").exists():
        return None
    args = ["--resume", str(out)] if (out / "config.toml").exists() else [
        "--config", "configs/paper_reinforce.toml", "--preset", preset, "--seed", str(seed), "--out", str(out)]
    logf = open(RUNS / f"rf-{preset}-s{seed}.log", "a")
    proc = subprocess.Popen([PY, "train", *args], cwd=REPO, env=ENV, stdout=logf, stderr=subprocess.STDOUT)
    log(f"start {out.name} pid {proc.pid} {' '.join(args[:1])}")
    return {"preset": preset, "seed": seed, "out": out, "proc": proc, "seen": set()}


def env_steps(out):
    try:
        with open(out / "metrics.csv") as f:
            last = f.readlines()[-1].split(",")
        return int(float(last[0]))
    except Exception:
        return 0


def evaluate(run, ckpt):
    dest = run["out"] / "val" / ckpt.stem
    r = subprocess.run([PY, "evaluate", str(ckpt), "--episodes", "5", "--seed", "100", "--no-figures", "--out", str(dest)],
                       cwd=REPO, env=ENV, capture_output=True, text=True)
    if r.returncode != 0:
        log(f"eval failed {ckpt}: {r.stderr.strip()[-300:]}")
        return None
    rows = list(csv.DictReader(open(dest / "episodes.csv")))
    walks = sum(1 for e in rows if e["fell"] == "False" and int(e["steps"]) >= 1000 and float(e["speed_mps"] or 0) >= 0.5)
    mean_speed = sum(float(e["speed_mps"] or 0) for e in rows) / len(rows)
    full = sum(1 for e in rows if e["fell"] == "False" and int(e["steps"]) >= 1000)
    steps = int(ckpt.stem.split("_")[-1])
    with open(run["out"] / "walk-log.csv", "a") as f:
        f.write(f"{steps},{ckpt.name},{full},{walks},{mean_speed:.3f}\n")
    log(f"{run['out'].name} @ {steps}: 1000-step {full}/5, walking {walks}/5, speed {mean_speed:.2f}")
    return walks


def tick(run):
    """Evaluate a new checkpoint; the run's end state (walked, budget, exited) or None."""
    ckpts = sorted((run["out"] / "checkpoints").glob("ckpt_*.safetensors"))
    for ckpt in ckpts[-1:]:
        if ckpt.name in run["seen"]:
            continue
        run["seen"].add(ckpt.name)
        walks = evaluate(run, _copy(ckpt, run))
        if walks == 5:
            shutil.copy(ckpt, run["out"] / "first-walker.safetensors")
            (run["out"] / "first-walker.txt").write_text(ckpt.name + "\n")
            return "walked"
    if env_steps(run["out"]) >= BUDGET:
        return "budget"
    if run["proc"].poll() is not None:
        return "exited"
    return None


def _copy(ckpt, run):
    dest = run["out"] / "val-ckpts" / ckpt.name
    dest.parent.mkdir(exist_ok=True)
    shutil.copy(ckpt, dest)
    return dest


def main():
    global RUNS, SEEDS
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=Path, default=RUNS)
    parser.add_argument("--seeds", default="0,1,2")
    parser.add_argument("--presets", default=",".join(PRESETS), help="which presets (default: both)")
    args = parser.parse_args()
    RUNS, SEEDS = args.runs.resolve(), [int(s) for s in args.seeds.split(",")]
    presets = [p for p in args.presets.split(",") if p]
    if not presets or set(presets) - set(PRESETS):
        parser.error(f"--presets takes a comma-separated list of {', '.join(PRESETS)}, got {args.presets!r}")
    RUNS.mkdir(parents=True, exist_ok=True)
    queues = {p: [s for s in SEEDS] for p in presets}
    active = {}
    while True:
        for preset in presets:
            if preset not in active and queues[preset]:
                run = None
                while queues[preset] and run is None:
                    run = start(preset, queues[preset].pop(0))
                if run:
                    active[preset] = run
        if not active:
            log("queue empty")
            return
        time.sleep(60)
        for preset, run in list(active.items()):
            state = tick(run)
            if state:
                if run["proc"].poll() is None:
                    run["proc"].send_signal(signal.SIGTERM)
                    run["proc"].wait(timeout=300)
                (run["out"] / "DONE").write_text(f"{state} at {env_steps(run['out'])}\n")
                log(f"stop {run['out'].name}: {state} at {env_steps(run['out'])}")
                del active[preset]


if __name__ == "__main__":
    main()
