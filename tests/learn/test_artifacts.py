"""Policy and checkpoint files hold data only: round trips, checksums, refusals, and a fuzz of the loaders."""

import json
import time

import numpy as np
import pytest
import torch
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planargait.errors import InputError
from planargait.learn import artifacts
from planargait.learn.policy import load_policy


def _tree():
    optimizer = torch.optim.Adam(torch.nn.Linear(3, 2).parameters())
    optimizer.step()
    return {
        "ints": [1, -2, 2**100], "floats": [1.5, float("inf")], "text": "ü", "none": None, "flag": True,
        "tensor": torch.arange(6, dtype=torch.float64).reshape(2, 3), "bytes": torch.tensor([1, 2], dtype=torch.uint8),
        "uint32": np.arange(7, dtype=np.uint32), "bools": np.array([True, False]), "scalar": np.float32(2.5),
        "tuple": ("MT19937", np.zeros((2, 2), np.float32), 3), "int_keys": {0: "a", 7: {"b": 1}},
        "marked": {"__planargait__": "tensor", "key": "not a reference"},
        "optimizer": optimizer.state_dict(), "pcg": np.random.default_rng(3).bit_generator.state,
    }


def test_a_tree_of_every_kind_survives_a_round_trip():
    tree = _tree()
    kind, back = artifacts.loads(artifacts.dumps(tree, "checkpoint"), "t")
    assert kind == "checkpoint"
    assert back["ints"] == [1, -2, 2**100] and back["floats"] == [1.5, float("inf")] and back["text"] == "ü"
    assert back["none"] is None and back["flag"] is True and back["scalar"] == 2.5
    assert torch.equal(back["tensor"], tree["tensor"]) and back["tensor"].dtype == torch.float64
    assert back["uint32"].dtype == np.uint32 and np.array_equal(back["uint32"], tree["uint32"])
    assert back["bools"].dtype == bool and back["tuple"][0] == "MT19937" and isinstance(back["tuple"], tuple)
    assert back["int_keys"] == {0: "a", 7: {"b": 1}} and back["marked"] == tree["marked"]
    assert back["pcg"] == tree["pcg"]
    optimizer = torch.optim.Adam(torch.nn.Linear(3, 2).parameters())
    optimizer.load_state_dict(back["optimizer"])
    assert optimizer.state_dict()["param_groups"][0]["betas"] == (0.9, 0.999)


def test_the_file_is_a_standard_safetensors_file(tmp_path):
    from safetensors import safe_open

    path = artifacts.write(tmp_path / "c.safetensors", _tree(), "checkpoint")
    with safe_open(str(path), "pt") as handle:
        assert "tensor" in handle.keys() and handle.metadata()["planargait.kind"] == "checkpoint"
        assert json.loads(handle.metadata()["planargait.tree"])["text"] == "ü"


@pytest.mark.parametrize("value", [np.array([object()], dtype=object), {"f": len}, {1.5: "float key"}, {1, 2}])
def test_what_is_not_data_is_refused_at_save_time(value):
    with pytest.raises(TypeError):
        artifacts.dumps({"x": value}, "policy")


def test_every_byte_is_covered_by_the_checksum():
    data = artifacts.dumps({"t": torch.ones(8), "n": 3}, "checkpoint")
    for index in (len(data) - 1, len(data) - 20):  # the tensor bytes
        damaged = bytearray(data)
        damaged[index] ^= 0x01
        with pytest.raises(InputError, match="damaged"):
            artifacts.loads(bytes(damaged), "t")
    with pytest.raises(InputError):
        artifacts.loads(data[:-3], "t")


def test_a_safetensors_file_from_elsewhere_is_not_taken_for_a_policy(tmp_path):
    from safetensors.torch import save_file

    save_file({"w": torch.zeros(2)}, str(tmp_path / "model.safetensors"))
    with pytest.raises(InputError, match="not a planargait policy or checkpoint"):
        load_policy(tmp_path / "model.safetensors")


def test_a_policy_file_whose_tensors_do_not_fit_its_network_is_one_error(tmp_path):
    from planargait.learn import TrainConfig

    payload = artifacts.policy_payload("reinforce", 22, 6, TrainConfig().to_dict(), {"trunk.0.weight": torch.zeros(1)},
                                       None)
    artifacts.write_policy(tmp_path / "p.safetensors", payload)
    with pytest.raises(InputError, match="do not fit its network"):
        load_policy(tmp_path / "p.safetensors")


def test_a_file_of_another_format_version_names_the_fix():
    data = artifacts.dumps({"n": 1}, "policy").replace(b'"planargait.format":"2"', b'"planargait.format":"9"')
    with pytest.raises(InputError, match="upgrade planargait"):
        artifacts.loads(data, "t")


# -- fuzz: whatever the bytes, a result or one InputError, quickly ----------------------------------------


@pytest.fixture(scope="module")
def valid_files(tmp_path_factory):
    from planargait.learn import TrainConfig, train

    run = train(TrainConfig(episodes=2), out=tmp_path_factory.mktemp("fuzz") / "run", quiet=True).run
    return [run.policy_path.read_bytes(), run.checkpoints()[-1].read_bytes()]


FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def _load_quietly(tmp_path, data: bytes, name: str) -> None:
    path = tmp_path / name
    path.write_bytes(data)
    start = time.perf_counter()
    try:
        load_policy(path)
    except InputError:
        pass
    assert time.perf_counter() - start < 5.0  # no hang


@FUZZ
@given(data=st.binary(max_size=4096), name=st.sampled_from(["policy.safetensors", "x.pt", "ckpt.safetensors"]))
def test_random_bytes_never_crash_the_loaders(tmp_path, data, name):
    _load_quietly(tmp_path, data, name)
    try:
        artifacts.loads(data, "fuzz")
    except InputError:
        pass


@FUZZ
@given(which=st.integers(0, 1), edits=st.lists(st.tuples(st.floats(0, 1), st.integers(0, 255)), min_size=1,
                                                max_size=8), cut=st.one_of(st.none(), st.floats(0, 1)))
def test_damaged_policy_and_checkpoint_files_never_crash_the_loaders(tmp_path, valid_files, which, edits, cut):
    data = bytearray(valid_files[which])
    header = 8 + int.from_bytes(data[:8], "little")
    for where, value in edits:  # mostly in the header and the tree, where the parser works hardest
        data[min(int(where * header), len(data) - 1)] = value
    if cut is not None:
        data = data[: int(cut * len(data))]
    _load_quietly(tmp_path, bytes(data), "policy.safetensors")


@FUZZ
@given(tree=st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(), st.floats(), st.text(max_size=8)),
    lambda children: st.one_of(st.lists(children, max_size=4), st.dictionaries(st.text(max_size=6), children, max_size=4)),
    max_leaves=20))
def test_well_formed_files_with_any_tree_give_a_policy_or_one_error(tmp_path, tree):
    data = artifacts.dumps({"format": artifacts.POLICY_FORMAT, "algo": "reinforce", "anything": tree}, "policy")
    _load_quietly(tmp_path, data, "p.safetensors")
    data = artifacts.dumps({"algo": "ppo", "counters": tree, "sb3": tree, "config": tree}, "checkpoint")
    _load_quietly(tmp_path, data, "c.safetensors")
