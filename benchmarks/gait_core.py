"""Cost of the gait core relative to simulating the walker, measured side by side.

Prints, as ratios to the time PyBullet takes for 1000 control steps of the
walker (4 substeps each, random torques, bare stepping loop of benchmarks/common.py):

- a full gait report of a 1000-step two-leg trajectory (event detection from
  raw contact, cycles, PCA and plane per cycle, gait measures);
  target <= 2 % of the simulation time;
- the planar-reward accumulator per step (append every step, a plane fit at
  each heel strike); target <= 3 % of one simulated control step.

Each measurement is the best of several interleaved repeats (this machine is noisy).
Run: .venv/bin/python benchmarks/gait_core.py
"""

from __future__ import annotations

import time

from common import bare_seconds

from planargait.gait.accumulator import PlanarAccumulator
from planargait.gait.report import gait_report
from planargait.gait.synthetic import synthetic_trajectory
from planargait.gait.trajectory import recording_from_trajectory

STEPS = 1000
REPEATS = 5


def time_report(arrays) -> float:
    start = time.perf_counter()
    gait_report(recording_from_trajectory(arrays))
    return time.perf_counter() - start


def time_accumulator(angles, strikes) -> float:
    accumulator = PlanarAccumulator()
    start = time.perf_counter()
    for step in range(STEPS):
        accumulator.append(angles[step])
        for leg in (0, 1):
            if strikes[step, leg]:
                accumulator.close_cycle(leg, keep_last=2)
    return time.perf_counter() - start


def main() -> None:
    arrays = synthetic_trajectory(steps=STEPS)
    recording = recording_from_trajectory(arrays)
    angles, strikes = arrays["elevation"], recording.heel_strike
    time_report(arrays)  # warm caches and imports
    sim, report, accumulate = [], [], []
    for _ in range(REPEATS):
        sim.append(bare_seconds(STEPS, repeats=1))
        report.append(time_report(arrays))
        accumulate.append(time_accumulator(angles, strikes))
    sim_s, report_s, acc_s = min(sim), min(report), min(accumulate)
    print(f"PyBullet walker, {STEPS} bare control steps:   {sim_s * 1e3:8.1f} ms ({sim_s / STEPS * 1e6:.0f} us/step)")
    print(f"gait report of a {STEPS}-step trajectory:        {report_s * 1e3:8.2f} ms")
    print(f"planar accumulator, per step:                  {acc_s / STEPS * 1e6:8.2f} us "
          f"({int(strikes.sum())} heel strikes)")
    print(f"ratio report / simulation:       {report_s / sim_s * 100:6.2f} %  (target <= 2 %)")
    print(f"ratio accumulator / sim step:    {acc_s / sim_s * 100:6.2f} %  (target <= 3 %)")


if __name__ == "__main__":
    main()
