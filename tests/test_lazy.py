"""planargait.lazy: a package's names load with their module on first use."""

import subprocess
import sys

import pytest


def test_lazy_names_are_the_modules_own_and_unknown_names_fail():
    import planargait.learn as learn
    import planargait.pipelines as pipelines
    from planargait.learn.config import TrainConfig
    from planargait.pipelines.analysis import analyze

    assert learn.TrainConfig is TrainConfig and pipelines.analyze is analyze
    assert {"train", "load_policy", "TrainConfig"} <= set(dir(learn))
    with pytest.raises(AttributeError, match="has no attribute 'nope'"):
        learn.nope


def test_importing_the_packages_imports_no_module_of_theirs_until_a_name_is_used():
    probe = ("import sys, planargait.learn, planargait.pipelines; "
             "print(sorted(m for m in ('planargait.learn.trainer', 'planargait.pipelines.evaluation', 'torch') "
             "if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
