"""The networks a learned policy acts with: the authors' MLP, its exactly left-right symmetric form, and
the log-prior of a policy learned on top of the heading rule (learning/sac.py trains them)."""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn

from ..swimmer.actions import MIRROR, N_ACTIONS
from ..swimmer.state import mirror_states


def mlp(n_in: int, n_out: int, hidden: int) -> nn.Sequential:
    """Linear-LayerNorm-ReLU twice, then Linear (the authors')."""
    def block(a: int) -> list[nn.Module]:
        return [nn.Linear(a, hidden), nn.LayerNorm(hidden), nn.ReLU()]
    return nn.Sequential(*block(n_in), *block(hidden), nn.Linear(hidden, n_out))


class Mirrored(nn.Module):
    """`net` made exactly left-right symmetric: out(z) = (net(z) + swap(net(mirror(z)))) / 2, with mirror the
    reflection of a normalised state (swimmer.state.mirror_states, a signed permutation of the raw state)
    and swap exchanging A1 and A2. Mirrored data teach a plain network the symmetry only up to its
    fitting error, which is the size of the action gaps here (docs/learning.md)."""

    def __init__(self, net: nn.Module, kind: str, mean: np.ndarray, std: np.ndarray):
        super().__init__()
        self.net = net
        a = mirror_states(np.eye(len(mean)), kind)  # raw: mirror(s) = s @ a
        # normalised: mirror(z) = z @ (diag(std) a diag(1/std)) + (mean @ a - mean) / std
        self.register_buffer("a", torch.as_tensor(std[:, None] * a / std[None, :], dtype=torch.float32))
        self.register_buffer("b", torch.as_tensor((mean @ a - mean) / std, dtype=torch.float32))

    def forward(self, z: torch.Tensor) -> torch.Tensor:
        return 0.5 * (self.net(z) + self.net(z @ self.a + self.b)[..., MIRROR])


def prior_logits(rule_actions, epsilon: float) -> torch.Tensor:
    """log pi0 for the rule's actions (any shape of ints): log(1 - eps) on each, log(eps / 3) elsewhere."""
    a = torch.as_tensor(rule_actions, dtype=torch.int64)
    out = torch.full((*a.shape, N_ACTIONS), math.log(epsilon / (N_ACTIONS - 1)))
    return out.scatter_(-1, a[..., None], math.log(1 - epsilon))
