"""planargait: a human-like bipedal gait from planar covariation of elevation angles.

Reproduces and extends Yamano, Kurokawa, Sakai and Hashimoto, "Realization of a
Human-like Gait for a Bipedal Robot Based on Gait Analysis", Machines 2024,
12(2), 92. Subpackages follow the data flow: :mod:`planargait.gait` (gait
analysis, NumPy/SciPy only) -> simulation -> learning -> :mod:`planargait.report`
(figures and reports), with :mod:`planargait.cli` on top.
"""

__version__ = "0.3.0"


def __getattr__(name: str):
    # Lazy: importing planargait (or planargait.gait) must not import torch.
    if name == "load_policy":
        from planargait.learn.policy import load_policy

        return load_policy
    raise AttributeError(f"module 'planargait' has no attribute {name!r}")


def _register() -> None:
    from planargait.sim import register_envs

    register_envs()


_register()
