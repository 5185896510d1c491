"""Experiment sweeps on Ray Tune: seeds x reward variants x learners (an optional extra: planargait[ray])."""

from planargait.sweep.spec import SweepSpec, Trial, load_sweep, parse_sweep

__all__ = ["SweepSpec", "Trial", "load_sweep", "parse_sweep"]
