import pytest

from planargait.errors import InputError
from planargait.sweep.spec import load_sweep, parse_sweep


def test_grid_and_random_samples_cross():
    spec = parse_sweep({
        "base": {"algo": "reinforce", "episodes": 3},
        "grid": {"preset": ["proposed", "comparative"], "seed": [0, 1]},
        "random": {"samples": 2, "seed": 5, "reinforce.policy_lr": {"loguniform": [1e-5, 1e-3]},
                   "reinforce.activation": {"choice": ["tanh", "relu"]}},
    })
    assert len(spec.trials) == 8
    assert spec.swept == ["preset", "seed", "reinforce.policy_lr", "reinforce.activation"]
    lrs = {t.config.reinforce.policy_lr for t in spec.trials}
    assert len(lrs) == 2 and all(1e-5 <= lr <= 1e-3 for lr in lrs)
    assert {t.config.preset for t in spec.trials} == {"proposed", "comparative"}
    assert spec.trials[0].config.episodes == 3
    again = parse_sweep({"base": {"algo": "reinforce"}, "grid": {"seed": [0]},
                         "random": {"samples": 2, "seed": 5, "reinforce.policy_lr": {"loguniform": [1e-5, 1e-3]}}})
    assert {t.config.reinforce.policy_lr for t in again.trials} == lrs  # same seed, same draws


def test_shipped_sweeps_parse_at_both_scales():
    paper = load_sweep("sweeps/paper.toml")
    assert len(paper.trials) == 10 and paper.trials[0].config.steps == 2_000_000
    smoke = load_sweep("sweeps/paper.toml", smoke=True)
    assert len(smoke.trials) == 4 and smoke.trials[0].config.steps == 32768 and smoke.eval_episodes == 1
    ablation = load_sweep("sweeps/ablation.toml")
    assert {t.config.preset for t in ablation.trials} == {"proposed", "planar_deg", "heel_bonus", "pv3", "comparative"}
    matrix = load_sweep("sweeps/matrix_ppo.toml")
    assert len(matrix.trials) == 35 and matrix.records_prefix == "matrix-ppo" and matrix.eval_seed == 1000
    off = [t for t in matrix.trials if t.params["condition"] == "humanlike_no_planar"]
    assert off and all(t.config.reward_weights == {"planar": 0.0} and t.config.ppo.mirror_policy for t in off)
    reinforce = load_sweep("sweeps/matrix_reinforce.toml")
    assert len(reinforce.trials) == 10 and reinforce.trials[0].config.reinforce.max_env_steps == 20_000_000
    kinematics = load_sweep("sweeps/matrix_kinematics.toml")
    assert len(kinematics.trials) == 10 and kinematics.records_prefix == "matrix-ppo"
    def stages(trial):
        return [stage for inner in trial.recipe["alternatives"].values() for stage in inner["stages"]]

    off = [t for t in kinematics.trials if t.params["condition"] == "kinematics_no_planar"]
    assert all(len(stages(t)) == 4 for t in off)
    assert all(stage["config"]["reward_weights"]["planar"] == 0.0 and stage["config"]["seed"] == t.params["seed"]
               for t in off for stage in stages(t))
    smoke = load_sweep("sweeps/matrix_kinematics.toml", smoke=True)
    assert len(smoke.trials) == 2 and all(stage["config"]["steps"] == 1024 for stage in stages(smoke.trials[0]))
    for name in ("matrix_ppo", "matrix_reinforce", "reinforce_ablation", "matrix_kinematics"):
        assert load_sweep(f"sweeps/{name}.toml").records_prefix  # a smoke run must not write the real records
        assert load_sweep(f"sweeps/{name}.toml", smoke=True).records_prefix is None


def test_conditions_change_one_thing_each_and_cross_the_grid():
    spec = parse_sweep({
        "base": {"algo": "reinforce", "episodes": 3},
        "grid": {"seed": [0, 1]},
        "conditions": {"walks": {}, "no_bootstrap": {"reinforce.bootstrap_truncation": False},
                       "gamma": {"reinforce": {"gamma": 0.99}}},
    })
    assert spec.swept == ["condition", "seed"] and len(spec.trials) == 6
    by_id = {t.trial_id: t.config for t in spec.trials}
    assert by_id["condition=walks,seed=1"].reinforce.bootstrap_truncation is True
    assert by_id["condition=no_bootstrap,seed=0"].reinforce.bootstrap_truncation is False
    assert by_id["condition=gamma,seed=0"].reinforce.gamma == 0.99
    assert by_id["condition=no_bootstrap,seed=0"].reinforce.gamma == by_id["condition=walks,seed=0"].reinforce.gamma
    ablation = load_sweep("sweeps/reinforce_ablation.toml")
    assert len(ablation.trials) == 18 and ablation.eval_seed == 1000
    old = next(t.config.reinforce for t in ablation.trials if t.params["condition"] == "old_settings")
    assert (old.value_steps, old.log_std_bound, old.mean_squash, old.gamma, old.normalize_obs) == (1, "clamp", "none", 0.99, False)


@pytest.mark.parametrize(
    "data, message",
    [
        ({"grids": {}}, "unknown sweep table"),
        ({"grid": {"preset": []}}, "grid.preset is empty"),
        ({"grid": {"preset": "proposed"}}, "must be a list"),
        ({"grid": {"presett": ["proposed"]}}, "unknown config key"),
        ({"grid": {"seed": ["zero"]}}, "seed must be a int"),
        ({"grid": {"preset": ["walk"]}}, "unknown reward preset"),
        ({"base": {"episodes": "many"}}, "episodes must be a int"),
        ({"evaluate": {"episodes": 0}}, "evaluate.episodes"),
        ({"evaluate": {"runs": 1}}, "unknown [evaluate] key"),
        ({"random": {"samples": 0}}, "random.samples"),
        ({"random": {"samples": 2, "reinforce.gamma": {"normal": [0, 1]}}}, "unknown distribution"),
        ({"random": {"samples": 2, "reinforce.gamma": {"uniform": [1, 0]}}}, "low < high"),
        ({"grid": {"seed": [1, 1]}}, "same settings"),
        ({"conditions": {"a": 3}}, "conditions.a must be a table"),
        ({"conditions": {"a b": {}}}, "condition name 'a b'"),
        ({"conditions": {"a": {"reinforce.gama": 1.0}}}, "unknown config key"),
        ({"recipe": 3}, "recipe must be a recipe file's path"),
        ({"recipe": "recipes/missing.toml"}, "no such recipe file"),
        ({"recipe": "recipes/kinematics_58.toml", "grid": {"sed": [0]}}, "unknown config key"),
    ],
)
def test_bad_sweep_files_name_the_field(data, message):
    with pytest.raises(InputError) as error:
        parse_sweep(data)
    assert message in str(error.value) and "\n" not in str(error.value)


def test_missing_and_broken_files(tmp_path):
    with pytest.raises(InputError, match="no such sweep file"):
        load_sweep(tmp_path / "none.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[grid\n")
    with pytest.raises(InputError, match="not valid TOML"):
        load_sweep(bad)


def test_without_ray_the_sweep_says_how_to_install_it(monkeypatch):
    import builtins

    from planargait.sweep.runner import require_ray

    real_import = builtins.__import__

    def no_ray(name, *args, **kwargs):
        if name == "ray" or name.startswith("ray."):
            raise ImportError("No module named 'ray'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ray)
    with pytest.raises(InputError, match=r"pip install 'planargait\[ray\]'"):
        require_ray()
