"""What the commands run: evaluation with its figures, ``analyze`` and the demo.

The layer above :mod:`planargait.evaluate` (the numbers) and :mod:`planargait.report`
(figures and documents), so that neither of those imports the other's pipeline.
"""

from planargait.pipelines.analysis import Analysis, analyze, resolve_input
from planargait.pipelines.demo import DemoResult, demo_walkers, run_demo
from planargait.pipelines.evaluation import evaluate

__all__ = ["Analysis", "DemoResult", "analyze", "demo_walkers", "evaluate", "resolve_input", "run_demo"]
