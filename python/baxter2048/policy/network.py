"""The Q-network (three fully connected layers of 500 ReLU units, one output per action), the masked
greedy choice, and its files. Everything saved loads with torch.load(..., weights_only=True):

- a weights file (WEIGHTS_FORMAT, what `assets/dqn.pt` is): architecture, state_dict (float16 by
  default), meta (the config and how the weights were made);
- a training checkpoint (CHECKPOINT_FORMAT, written by the trainer): architecture, config, the online
  network as "online", and everything else a resumed run needs.
Either one gives a network. `OneHotQNetwork` is the same network as the trainer's batch loop holds it:
the first layer as a table read at the input's ones.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

import torch
import torch.nn.functional as F
from torch import nn

from baxter2048.policy.encoding import ActiveInputs, input_size

SHIPPED_WEIGHTS = Path(__file__).resolve().parent.parent / "assets" / "dqn.pt"
WEIGHTS_FORMAT = "baxter2048-dqn-weights"
CHECKPOINT_FORMAT = "baxter2048-dqn-checkpoint"


class QNetwork(nn.Module):
    def __init__(self, history: int = 2, num_values: int = 17, hidden: tuple[int, ...] = (500, 500, 500)):
        super().__init__()
        self.history, self.num_values, self.hidden = history, num_values, tuple(hidden)
        layers: list[nn.Module] = []
        width = input_size(history, num_values)
        for h in hidden:
            layers += [nn.Linear(width, h), nn.ReLU()]
            width = h
        layers.append(nn.Linear(width, 4))
        self.layers = nn.Sequential(*layers)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.layers(x)

    def architecture(self) -> dict:
        return {"history": self.history, "num_values": self.num_values, "hidden": list(self.hidden)}



class _RowSum(torch.autograd.Function):
    """x @ table for a 0/1 matrix x given by the positions of its ones: the rows of the table summed
    (embedding_bag), and for the gradient x^T @ grad with x made dense, one product (several times faster
    here than embedding_bag's own backward)."""

    @staticmethod
    def forward(ctx, table: torch.Tensor, inputs: ActiveInputs) -> torch.Tensor:
        ctx.inputs, ctx.width = inputs, table.shape[0]
        return F.embedding_bag(inputs.columns, table, inputs.offsets, mode="sum")

    @staticmethod
    def backward(ctx, grad: torch.Tensor):
        return ctx.inputs.dense(ctx.width).t() @ grad, None


class OneHotQNetwork(nn.Module):
    """QNetwork's maths for an input given by its ones (encoding.active_inputs): the first layer held as
    a table, a row per input (the transpose of QNetwork's first weight), so about 50 rows of 824 are summed
    instead of an 824-wide product; the other layers are QNetwork's. copy_to() and load_network() convert
    exactly (a transpose)."""

    def __init__(self, net: QNetwork):
        """The same network as net, with a copy of its weights."""
        super().__init__()
        self.history, self.num_values, self.hidden = net.history, net.num_values, net.hidden
        self.table = nn.Parameter(net.layers[0].weight.detach().t().contiguous())
        self.bias = nn.Parameter(net.layers[0].bias.detach().clone())
        self.rest = copy.deepcopy(net.layers[1:])  # ReLU, Linear, ..., Linear: QNetwork's after its first layer

    def forward(self, inputs: ActiveInputs) -> torch.Tensor:
        return self.rest(_RowSum.apply(self.table, inputs) + self.bias)

    @torch.no_grad()
    def load_network(self, net: QNetwork) -> None:
        self.table.copy_(net.layers[0].weight.t())
        self.bias.copy_(net.layers[0].bias)
        self.rest.load_state_dict(net.layers[1:].state_dict())

    @torch.no_grad()
    def copy_to(self, net: QNetwork) -> QNetwork:
        """net (of the same architecture) given these weights: what is evaluated and saved."""
        net.layers[0].weight.copy_(self.table.t())
        net.layers[0].bias.copy_(self.bias)
        net.layers[1:].load_state_dict(self.rest.state_dict())
        return net

    def architecture(self) -> dict:
        return {"history": self.history, "num_values": self.num_values, "hidden": list(self.hidden)}


def masked_argmax(q: torch.Tensor, legal: torch.Tensor) -> torch.Tensor:
    """Best legal action a row (illegal moves are never chosen)."""
    return q.masked_fill(~legal, -math.inf).argmax(dim=1)


def load_file(path: Path) -> dict:
    """A weights file or a checkpoint, checked to be one: FileNotFoundError or ValueError naming the file
    (in our words: torch's own suggest an unsafe load)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"DQN weights file not found: {path}")
    try:
        obj = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types for a damaged or foreign file
        raise ValueError(f"cannot read DQN weights/checkpoint {path}: the file is damaged or not a baxter2048 DQN "
                         f"weights or checkpoint file ({type(exc).__name__})") from None
    if not isinstance(obj, dict) or obj.get("format") not in (WEIGHTS_FORMAT, CHECKPOINT_FORMAT):
        raise ValueError(f"{path} is not a baxter2048 DQN weights or checkpoint file")
    return obj


def network_of(path: Path, arch) -> QNetwork:
    """The (untrained) QNetwork of a file's architecture entry: ValueError naming the file if it is not one."""
    try:
        return QNetwork(int(arch["history"]), int(arch["num_values"]), tuple(int(h) for h in arch["hidden"]))
    except (KeyError, TypeError, ValueError, RuntimeError) as exc:
        raise ValueError(f"{path}: its architecture {arch!r} is not one of a Q-network "
                         f"({type(exc).__name__}: {exc})") from None


def check_weights(path: Path, what: str, weights, net: nn.Module) -> None:
    """`weights` (a state_dict read from `path`) fit `net` - the same names, the same shapes - and are
    all finite: ValueError naming the file, `what`, and the first tensor that is not right."""
    if not isinstance(weights, dict):
        raise ValueError(f"{path}: {what} is not a set of weights")
    expected = {k: v.shape for k, v in net.state_dict().items()}
    missing, extra = sorted(expected.keys() - weights.keys()), sorted(weights.keys() - expected.keys())
    if missing or extra:
        raise ValueError(f"{path}: {what} does not fit its architecture"
                         + (f"; missing {', '.join(missing)}" if missing else "")
                         + (f"; unknown {', '.join(map(str, extra))}" if extra else ""))
    for k, shape in expected.items():
        v = weights[k]
        if not isinstance(v, torch.Tensor) or tuple(v.shape) != tuple(shape):
            got = tuple(v.shape) if isinstance(v, torch.Tensor) else type(v).__name__
            raise ValueError(f"{path}: {what}'s {k} has shape {got}, its architecture needs {tuple(shape)}")
        if not v.is_floating_point() or not bool(torch.isfinite(v).all()):
            raise ValueError(f"{path}: {what}'s {k} holds values that are not finite numbers (NaN or infinite)")


def network_from_file(path: Path) -> tuple[QNetwork, dict]:
    """The network a weights file or a checkpoint describes (in eval mode), and the file's contents; a file
    whose weights do not fit its architecture or are not finite is refused (ValueError naming the file)."""
    obj = load_file(path)
    net = network_of(path, obj.get("architecture"))
    weights_file = obj["format"] == WEIGHTS_FORMAT
    what = "the DQN network" if weights_file else "its online network"
    state = obj.get("state_dict" if weights_file else "online")
    check_weights(path, what, state, net)
    net.load_state_dict({k: v.float() for k, v in state.items()})
    net.eval()
    return net, obj


def save_weights(path: Path, net: QNetwork, meta: dict, half: bool = True) -> None:
    """The shippable file: architecture + weights (float16 by default: half the size, same argmax moves
    in the evaluation MODELS.md reports) + how they were made."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    state = {k: (v.half() if half else v.clone()) for k, v in net.state_dict().items()}
    obj = {
        "format": WEIGHTS_FORMAT,
        "version": 1,
        "architecture": net.architecture(),
        "state_dict": state,
        "meta": meta,
    }
    tmp = path.with_name(path.name + ".tmp")
    torch.save(obj, tmp)
    tmp.replace(path)
