"""The batch loop's learning iteration without autograd: OneHotQNetwork's forward and backward written
out, each gradient written into its parameter's .grad (kept from one iteration to the next, never freed
and made again), then the trainer's own optimizer's step (torch.optim.Adam: the checkpoint saves it as
before).

The maths is autograd's: the same products, ReLU masks and loss gradient; only the order of some sums
differs, so losses and weights agree to float rounding (tests/python/test_dqn_backprop.py). Why: at
minibatch 16 a learning iteration is a dozen small products, and autograd's graph and its freshly made
gradients (3.7 MB a step) cost a tenth of the iteration (bench dqn).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

from baxter2048.policy.encoding import ActiveInputs
from baxter2048.policy.network import OneHotQNetwork


class LearningStep:
    """loss(net(x)[action], y), its gradient, and the optimizer's step, for one minibatch (`optimizer`
    over net.parameters(), reading their .grad)."""

    def __init__(self, net: OneHotQNetwork, optimizer: torch.optim.Optimizer, loss: str = "mse"):
        if loss not in ("mse", "huber"):
            raise ValueError(f"loss must be 'mse' or 'huber', got {loss!r}")
        self.net, self.optimizer, self.loss = net, optimizer, loss
        self.linears = [m for m in net.rest if isinstance(m, torch.nn.Linear)]
        for p in net.parameters():
            if p.grad is None:
                p.grad = torch.zeros_like(p)

    def __call__(self, x: ActiveInputs, action: torch.Tensor, y: torch.Tensor) -> float:
        """One learning iteration on a minibatch: x its inputs, action int64[B], y float32[B] the TD
        targets. Returns the loss (before the step)."""
        net, n = self.net, len(x)
        with torch.no_grad():
            # forward, keeping each layer's output (after its ReLU) for the backward pass
            outputs = [F.embedding_bag(x.columns, net.table, x.offsets, mode="sum").add_(net.bias).relu_()]
            for layer in self.linears[:-1]:
                outputs.append(torch.addmm(layer.bias, outputs[-1], layer.weight.t()).relu_())
            last = self.linears[-1]
            q = torch.addmm(last.bias, outputs[-1], last.weight.t())
            diff = q.gather(1, action[:, None]).squeeze(1) - y
            if self.loss == "mse":  # mean((q - y)^2): gradient 2 (q - y) / B
                loss = diff.square().mean()
                dq_taken = diff.mul(2.0 / n)
            else:  # smooth_l1 (beta 1): gradient clamp(q - y, -1, 1) / B
                loss = F.smooth_l1_loss(diff, torch.zeros_like(diff))
                dq_taken = diff.clamp(-1.0, 1.0).div_(n)
            grad = torch.zeros_like(q).scatter_(1, action[:, None], dq_taken[:, None])
            # backward through the linear layers, last first
            for layer, inp in zip(reversed(self.linears), reversed(outputs), strict=True):
                torch.mm(grad.t(), inp, out=layer.weight.grad)
                torch.sum(grad, 0, out=layer.bias.grad)
                grad = torch.mm(grad, layer.weight).masked_fill_(inp <= 0, 0.0)  # ReLU's gradient
            # the first layer: x^T @ grad with x the dense 0/1 input (one product beats a scatter of rows)
            torch.mm(x.dense(net.table.shape[0]).t(), grad, out=net.table.grad)
            torch.sum(grad, 0, out=net.bias.grad)
        self.optimizer.step()
        return float(loss)
