"""Reading DQN weights files and checkpoints (policy.network.network_from_file): every file that does not
give a finite network of its own architecture is refused in our words, naming the file and what is wrong."""

import pytest
import torch
from baxter2048.policy import network


class _NotWeights:  # a pickled object that torch's safe loader refuses
    pass


def _weights_file(tmp_path, change=None):
    net = network.QNetwork(hidden=(8, 8))
    path = tmp_path / "w.pt"
    network.save_weights(path, net, {})
    if change is not None:
        obj = torch.load(path, weights_only=True)
        change(obj)
        torch.save(obj, path)
    return path


@pytest.mark.parametrize("content", [b"\x80\x02 not a torch file", "pickle"])
def test_a_file_torch_cannot_read_safely_is_refused_in_our_words(tmp_path, content):
    path = tmp_path / "w.pt"
    if content == "pickle":
        torch.save({"x": _NotWeights()}, path)
    else:
        path.write_bytes(content)
    with pytest.raises(ValueError) as exc:
        network.network_from_file(path)
    message = str(exc.value)
    assert message.startswith(f"cannot read DQN weights/checkpoint {path}: the file is damaged")
    assert "weights_only" not in message and "unsafe" not in message.lower()


def _nan(obj):
    obj["state_dict"]["layers.2.weight"][0, 0] = float("nan")


def _inf(obj):
    obj["state_dict"]["layers.4.bias"][1] = float("inf")


def _narrow(obj):
    obj["state_dict"]["layers.2.weight"] = torch.zeros(8, 7, dtype=torch.float16)


def _missing(obj):
    del obj["state_dict"]["layers.0.bias"]


def _no_architecture(obj):
    del obj["architecture"]


def _bad_architecture(obj):
    obj["architecture"] = {"history": 2, "num_values": 17, "hidden": ["wide"]}


def _not_a_tensor(obj):
    obj["state_dict"]["layers.0.bias"] = [0.0] * 8


def _no_state(obj):
    del obj["state_dict"]


@pytest.mark.parametrize(("change", "message"), [
    (_nan, "the DQN network's layers.2.weight holds values that are not finite"),
    (_inf, "the DQN network's layers.4.bias holds values that are not finite"),
    (_narrow, "the DQN network's layers.2.weight has shape (8, 7), its architecture needs (8, 8)"),
    (_missing, "the DQN network does not fit its architecture; missing layers.0.bias"),
    (_no_architecture, "its architecture None is not one of a Q-network"),
    (_bad_architecture, "is not one of a Q-network"),
    (_not_a_tensor, "the DQN network's layers.0.bias has shape list"),
    (_no_state, "the DQN network is not a set of weights"),
])
def test_weights_that_do_not_fit_or_are_not_finite_are_refused_naming_the_file(tmp_path, change, message):
    path = _weights_file(tmp_path, change)
    with pytest.raises(ValueError) as exc:
        network.network_from_file(path)
    assert str(exc.value).startswith(f"{path}: ") and message in str(exc.value)


def test_a_good_weights_file_loads_as_float32_in_eval_mode(tmp_path):
    net, obj = network.network_from_file(_weights_file(tmp_path))
    assert obj["format"] == network.WEIGHTS_FORMAT and not net.training
    assert all(p.dtype == torch.float32 for p in net.parameters()) and net.hidden == (8, 8)


def test_a_checkpoint_whose_online_network_is_not_finite_is_refused(tmp_path):
    net = network.QNetwork(hidden=(8, 8))
    online = {k: v.clone() for k, v in net.state_dict().items()}
    online["layers.0.weight"][3, 3] = float("nan")
    path = tmp_path / "checkpoint.pt"
    torch.save({"format": network.CHECKPOINT_FORMAT, "architecture": net.architecture(), "online": online}, path)
    with pytest.raises(ValueError, match="its online network's layers.0.weight holds values that are not finite"):
        network.network_from_file(path)
