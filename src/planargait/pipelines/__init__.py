"""What the commands run: evaluation with its figures, ``analyze`` and the demo.

The layer above :mod:`planargait.evaluate` (the numbers) and :mod:`planargait.report`
(figures and documents), so that neither of those imports the other's pipeline.
The names load on first use, so that ``analyze`` does not import torch.
"""

from planargait.lazy import lazy_exports

_HOMES = {"Analysis": "analysis", "analyze": "analysis", "resolve_input": "analysis", "DemoResult": "demo",
          "demo_walkers": "demo", "run_demo": "demo", "evaluate": "evaluation"}

__all__ = sorted(_HOMES)


__getattr__, __dir__ = lazy_exports(__name__, globals(), _HOMES)
