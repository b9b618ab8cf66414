"""The networks a learned policy acts with: the authors' MLP and the log-prior of a policy learned on top of the heading rule (learning/sac.py trains them)."""

from __future__ import annotations

import math

import torch
from torch import nn

from ..swimmer.actions import N_ACTIONS


def mlp(n_in: int, n_out: int, hidden: int) -> nn.Sequential:
    """Linear-LayerNorm-ReLU twice, then Linear (the authors')."""
    def block(a: int) -> list[nn.Module]:
        return [nn.Linear(a, hidden), nn.LayerNorm(hidden), nn.ReLU()]
    return nn.Sequential(*block(n_in), *block(hidden), nn.Linear(hidden, n_out))


def prior_logits(rule_actions, epsilon: float) -> torch.Tensor:
    """log pi0 for the rule's actions (any shape of ints): log(1 - eps) on each, log(eps / 3) elsewhere."""
    a = torch.as_tensor(rule_actions, dtype=torch.int64)
    out = torch.full((*a.shape, N_ACTIONS), math.log(epsilon / (N_ACTIONS - 1)))
    return out.scatter_(-1, a[..., None], math.log(1 - epsilon))
