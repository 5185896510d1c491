"""planargait: a human-like bipedal gait from planar covariation of elevation angles.

Reproduces and extends Yamano, Kurokawa, Sakai and Hashimoto, "Realization of a
Human-like Gait for a Bipedal Robot Based on Gait Analysis", Machines 2024,
12(2), 92. Subpackages follow the data flow: :mod:`planargait.gait` (gait
analysis, NumPy/SciPy only) -> simulation -> learning -> :mod:`planargait.report`
(figures and reports), with :mod:`planargait.cli` on top.
"""

__version__ = "0.3.0"


from planargait.lazy import lazy_exports

# Lazy: importing planargait (or planargait.gait) must not import torch.
__getattr__, __dir__ = lazy_exports(__name__, globals(), {"load_policy": "learn.policy"})


def _register() -> None:
    from planargait.sim import register_envs

    register_envs()


_register()
