"""What the commands run: evaluation with its figures, ``analyze`` and the demo.

The layer above :mod:`planargait.evaluate` (the numbers) and :mod:`planargait.report`
(figures and documents), so that neither of those imports the other's pipeline.
The names load on first use, so that ``analyze`` does not import torch.
"""

from importlib import import_module

_HOMES = {"Analysis": "analysis", "analyze": "analysis", "resolve_input": "analysis", "DemoResult": "demo",
          "demo_walkers": "demo", "run_demo": "demo", "evaluate": "evaluation"}

__all__ = sorted(_HOMES)


def __getattr__(name: str):
    if name not in _HOMES:
        raise AttributeError(f"module 'planargait.pipelines' has no attribute {name!r}")
    value = getattr(import_module(f"planargait.pipelines.{_HOMES[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_HOMES])
