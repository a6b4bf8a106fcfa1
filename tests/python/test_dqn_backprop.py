"""The batch loop's hand-written learning iteration (policy.backprop.LearningStep) is autograd's: the same
gradients, the same losses and weights along a training run up to float rounding; and flushing denormal
floats to zero (train.denormals_flushed) leaves the weights as they are."""

import contextlib
import copy

import numpy as np
import pytest
import torch
import torch.nn.functional as F
from baxter2048.policy import backprop, encoding, network, train

torch.set_num_threads(1)

TINY = dict(steps=300, learning_starts=50, eval_every=300, eval_games=2, checkpoint_every=300, hidden="64,64,64")


def _minibatch(rng, n=16):
    """Random boards with history and actions, as active inputs."""
    boards = rng.integers(1, 2**63, size=(n, 3), dtype=np.uint64) & np.uint64(0x7777777777777777)
    boards[: n // 4, 2] = 0  # some games too young for a full history
    actions = rng.integers(-1, 4, size=(n, 2)).astype(np.int8)
    return encoding.active_inputs(boards, actions, 17)


def _autograd_grads(net, x, action, y, loss):
    q = net(x).gather(1, action[:, None]).squeeze(1)
    value = F.mse_loss(q, y) if loss == "mse" else F.smooth_l1_loss(q, y)
    net.zero_grad(set_to_none=True)
    value.backward()
    return value.item(), [p.grad.clone() for p in net.parameters()]


@pytest.mark.parametrize("loss", ["mse", "huber"])
def test_the_written_out_backward_pass_gives_autograds_loss_and_gradients(loss):
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    net = network.OneHotQNetwork(network.QNetwork(hidden=(64, 48, 32)))
    reference = copy.deepcopy(net)
    step = backprop.LearningStep(net, torch.optim.SGD(net.parameters(), lr=0.0), loss)
    for _ in range(3):
        x = _minibatch(rng)
        action = torch.from_numpy(rng.integers(0, 4, size=16))
        y = torch.randn(16) * (3.0 if loss == "huber" else 1.0)  # huber: both sides of its kink
        expected_loss, expected = _autograd_grads(reference, x, action, y, loss)
        got_loss = step(x, action, y)
        assert got_loss == pytest.approx(expected_loss, rel=1e-5)
        for p, g in zip(net.parameters(), expected, strict=True):
            assert torch.allclose(p.grad, g, rtol=1e-5, atol=1e-7)
        assert any(g.abs().max() > 1e-4 for g in expected)  # a gradient to compare


class _AutogradStep:
    """The learning iteration as autograd makes it (the batch loop before backprop)."""

    def __init__(self, net, optimizer, loss):
        self.net, self.optimizer, self.loss = net, optimizer, loss

    def __call__(self, x, action, y):
        q = self.net(x).gather(1, action[:, None]).squeeze(1)
        loss = F.mse_loss(q, y) if self.loss == "mse" else F.smooth_l1_loss(q, y)
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        self.optimizer.step()
        return loss.item()


def _record_losses(trainer):
    losses, inner = [], trainer.learning_step

    def recorded(*args):
        losses.append(inner(*args))
        return losses[-1]

    trainer.learning_step = recorded
    return losses


@pytest.mark.parametrize("options", [{}, {"symmetry_augment": True, "double_dqn": True, "loss": "huber"}])
def test_a_batch_run_learns_the_same_losses_and_weights_as_with_autograd(tmp_path, options):
    runs = {}
    for name in ("written", "autograd"):
        trainer = train.Trainer(train.DQNConfig(**{**TINY, **options}), tmp_path / name / "dqn.pt")
        if name == "autograd":
            trainer.learning_step = _AutogradStep(trainer.online, trainer.optimizer, trainer.cfg.loss)
        losses = _record_losses(trainer)
        (tmp_path / name).mkdir()
        trainer.run(progress=False)
        runs[name] = (trainer, losses)
    (written, a), (autograd, b) = runs["written"], runs["autograd"]
    assert len(a) == len(b) == 251
    assert np.allclose(a, b, rtol=1e-4, atol=1e-7)
    assert written.log["episodes"] == autograd.log["episodes"]  # the same moves chosen all along
    for p, q in zip(written.online.parameters(), autograd.online.parameters(), strict=True):
        assert torch.allclose(p, q, atol=1e-5)


def _denormals(optimizer) -> int:
    tiny = torch.finfo(torch.float32).tiny
    return sum(int(((s["exp_avg"] != 0) & (s["exp_avg"].abs() < tiny)).sum()) for s in optimizer.state.values())


def test_flushing_denormals_to_zero_leaves_the_weights_as_they_are(tmp_path, monkeypatch):
    """1,500 learning iterations: long enough for first moments of weights no longer learning to decay
    below 2^-126 (counted in the run without the flush, so that the comparison has something to show)."""
    options = dict(TINY, steps=1600, learning_starts=100, eval_every=1600, checkpoint_every=1600)
    runs = {}
    for flush in (True, False):
        if not flush:
            monkeypatch.setattr(train, "denormals_flushed", contextlib.nullcontext)
        trainer = train.Trainer(train.DQNConfig(**options), tmp_path / str(flush) / "dqn.pt")
        (tmp_path / str(flush)).mkdir()
        trainer.run(progress=False)
        runs[flush] = trainer
    assert _denormals(runs[False].optimizer) > 0 and _denormals(runs[True].optimizer) == 0
    for p, q in zip(runs[True].online.parameters(), runs[False].online.parameters(), strict=True):
        assert torch.equal(p, q)
