"""Offline discrete soft actor-critic (the paper's Algorithm 1) in torch.

Twin Q networks with Polyak-averaged targets, a softmax policy, and the expectations over the four
actions taken exactly. The critics' target follows the paper,
    y = r + gamma (1 - D) (min_i sum_a pi(a|s') Qt_i(s', a) + alpha H(pi(.|s'))),
the policy minimises sum_a pi(a|s) (alpha log pi(a|s) - min_i Q_i(s, a)) (the paper uses Q_1 alone;
the minimum of the twins is the usual, more cautious, choice), and alpha is tuned so that the
policy's entropy approaches target_entropy_ratio * log 4.

Transitions flagged `free` (the action could not have changed what followed) are credited to an
action drawn uniformly at each gradient step, so every action's value is learned there.

Prior (when the transitions carry a rule's actions, augment.Augmentation.prior): residual learning on
a rule. The prior pi0 puts 1 - prior_epsilon on the rule's action and the rest evenly on the others;
the policy's logits are log pi0(.|s) + net(s), and the entropy bonus alpha H(pi) becomes the penalty
-alpha KL(pi || pi0) in both the critics' target and the policy's loss (with a uniform pi0 that is
SAC's own objective, up to a constant). The policy then leaves the rule only where the critics rank
another action above it by about alpha log((1 - eps) / (eps / 3)), 0.33 at the defaults. alpha is
held at prior_alpha: tuning it to an entropy target has no meaning when pi0 sets the entropy.
"""

from __future__ import annotations

import csv
import io
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from ..controllers.networks import mlp, prior_logits
from ..swimmer.actions import N_ACTIONS
from .augment import Transitions
from .settings import SACConfig


class TwinQ(nn.Module):
    """Two critics of the mlp() shape evaluated as one batched network (one chain of bmm calls instead of two
    of matmuls: on a shared CPU the per-operation overhead, not arithmetic, sets the step time)."""

    def __init__(self, n_in: int, n_out: int, hidden: int, members: int = 2):
        super().__init__()
        nets = [mlp(n_in, n_out, hidden) for _ in range(members)]  # each initialised as mlp() is

        def stacked(layers, name, view):
            return nn.ParameterList([nn.Parameter(torch.stack([view(getattr(n[i], name).detach()) for n in nets])
                                                  .contiguous()) for i in layers])

        self.w = stacked((0, 3, 6), "weight", lambda t: t.T)  # (members, in, out)
        self.b = stacked((0, 3, 6), "bias", lambda t: t[None])  # (members, 1, out)
        self.g = stacked((1, 4), "weight", lambda t: t[None])
        self.beta = stacked((1, 4), "bias", lambda t: t[None])
        self.hidden = hidden

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(members, batch, n_out) action values."""
        z = x.expand(len(self.w[0]), *x.shape)
        for k in range(2):
            z = torch.baddbmm(self.b[k], z, self.w[k])
            z = F.relu(F.layer_norm(z, (self.hidden,)) * self.g[k] + self.beta[k])
        return torch.baddbmm(self.b[2], z, self.w[2])




@dataclass
class Normaliser:
    mean: np.ndarray
    std: np.ndarray

    @classmethod
    def fit(cls, s: np.ndarray) -> "Normaliser":
        std = s.std(axis=0)
        return cls(s.mean(axis=0), np.where(std > 1e-12, std, 1.0))

    def __call__(self, s: np.ndarray) -> np.ndarray:
        return (s - self.mean) / self.std


@dataclass
class Trained:
    policy: nn.Module
    normaliser: Normaliser
    curves: list[dict]
    seconds: float
    config: SACConfig
    critic: nn.Module | None = None
    prior_epsilon: float | None = None  # set when the policy's logits are net(s) + log pi0 (a prior)


def _deterministic(config: SACConfig) -> torch.Generator:
    torch.manual_seed(config.seed)
    torch.set_num_threads(config.threads)
    torch.use_deterministic_algorithms(True)
    # deterministic mode also NaN-fills every new tensor, a hundred fills a step that change no result
    torch.utils.deterministic.fill_uninitialized_memory = False
    return torch.Generator().manual_seed(config.seed)


def _networks(config: SACConfig, dim: int, norm: Normaliser) -> tuple[nn.Module, nn.Module, nn.Module]:
    """The policy, the twin critics and their frozen target copy."""
    policy = mlp(dim, N_ACTIONS, config.hidden)
    critic = TwinQ(dim, N_ACTIONS, config.hidden)
    target = TwinQ(dim, N_ACTIONS, config.hidden)
    target.load_state_dict(critic.state_dict())
    for p in target.parameters():
        p.requires_grad_(False)
    return policy, critic, target


class Learner:
    """The networks, their optimisers and the temperature, and one gradient step of all of them on a batch.

    `train` below feeds it batches of a fixed offline dataset; learning/dyna.py feeds it batches of a
    buffer that grows with the period map's rollouts."""

    names = ("q1_loss", "q2_loss", "mean_q", "entropy", "alpha", "policy_loss")

    def __init__(self, config: SACConfig, dim: int, norm: Normaliser, with_prior: bool = False):
        self.config, self.with_prior = config, with_prior
        self.policy, self.critic, self.target = _networks(config, dim, norm)
        self.log_alpha = torch.tensor(math.log(config.prior_alpha if with_prior else config.alpha_init),
                                      requires_grad=not with_prior)
        self.opt_pi = torch.optim.AdamW(self.policy.parameters(), lr=config.lr, weight_decay=config.weight_decay,
                                        fused=True)
        self.opt_q = torch.optim.AdamW(self.critic.parameters(), lr=config.lr, weight_decay=config.weight_decay,
                                       fused=True)
        self.opt_alpha = torch.optim.Adam([self.log_alpha], lr=config.alpha_lr)
        self.target_entropy = config.target_entropy_ratio * math.log(N_ACTIONS)
        self.target_params, self.online_params = list(self.target.parameters()), list(self.critic.parameters())

    def update(self, sb, ab, rb, s2b, disc, lp0=0.0, lp02=0.0) -> torch.Tensor:
        """One step on normalised states sb -> s2b, actions ab, rewards rb and discounts disc (gamma^k, 0 at
        the end); lp0 and lp02 the prior's log pi0 at both states (0: SAC's own entropy). Returns the
        batch's `names` as a tensor."""
        config = self.config
        alpha = self.log_alpha.exp().detach()

        # the policy's log pi relative to pi0: log pi itself for SAC's entropy (uniform pi0, a constant)
        logp = F.log_softmax(self.policy(sb) + lp0, -1)
        p = logp.exp()
        with torch.no_grad():  # the next state's policy enters the target only: no gradient through it
            logp2 = F.log_softmax(self.policy(s2b) + lp02, -1)
            p2 = logp2.exp()
        with torch.no_grad():
            v2 = (p2 * self.target(s2b)).sum(-1).min(0).values
            y = rb + disc * (v2 - alpha * (p2 * (logp2 - lp02)).sum(-1))
        q_all = self.critic(sb)
        pred = q_all.gather(2, ab[None, :, None].expand(2, -1, 1))[..., 0]
        losses = 0.5 * (pred - y).pow(2).mean(1)
        q_loss = losses.sum()
        self.opt_q.zero_grad(set_to_none=True)
        q_loss.backward()
        self.opt_q.step()

        q_min = q_all.detach().min(0).values  # the critics as they were for this batch
        pi_loss = (p * (alpha * (logp - lp0) - q_min)).sum(-1).mean()
        self.opt_pi.zero_grad(set_to_none=True)
        pi_loss.backward()
        self.opt_pi.step()

        entropy = -(p * logp).sum(-1).detach().mean()
        if not self.with_prior:
            alpha_loss = self.log_alpha * (entropy - self.target_entropy)
            self.opt_alpha.zero_grad(set_to_none=True)
            alpha_loss.backward()
            self.opt_alpha.step()

        with torch.no_grad():
            torch._foreach_lerp_(self.target_params, self.online_params, config.tau)
            return torch.stack([losses[0], losses[1], pred[0].mean(), entropy, alpha, pi_loss.detach()])


def train(data: Transitions, config: SACConfig = SACConfig(), progress=None) -> Trained:
    """Train on the transitions; same data, config and machine give the same weights, bit for bit."""
    gen = _deterministic(config)
    norm = Normaliser.fit(data.s)
    s = torch.as_tensor(norm(data.s), dtype=torch.float32)
    s2 = torch.as_tensor(norm(data.s2), dtype=torch.float32)
    a = torch.as_tensor(data.a, dtype=torch.int64)
    r = torch.as_tensor(data.r, dtype=torch.float32)
    # a transition spanning k decisions (Transitions.steps) is discounted by gamma^k
    discount = torch.as_tensor(config.gamma ** data.steps * ~data.done, dtype=torch.float32)
    free = torch.as_tensor(data.free)
    n, dim = s.shape
    with_prior = data.prior is not None
    if with_prior:
        log_prior, log_prior2 = prior_logits(data.prior, config.prior_epsilon), prior_logits(data.prior2, config.prior_epsilon)

    learner = Learner(config, dim, norm, with_prior)
    sums = torch.zeros(len(Learner.names))
    curves, count = [], 0
    started, cpu_started = time.perf_counter(), time.process_time()
    for step in range(1, config.steps + 1):
        idx = torch.randint(0, n, (config.batch,), generator=gen)
        ab = torch.where(free[idx], torch.randint(0, N_ACTIONS, (config.batch,), generator=gen), a[idx])
        lp0, lp02 = (log_prior[idx], log_prior2[idx]) if with_prior else (0.0, 0.0)
        sums += learner.update(s[idx], ab, r[idx], s2[idx], discount[idx], lp0, lp02)
        count += 1
        if step % config.log_every == 0 or step == config.steps:
            curves.append({"step": step, **dict(zip(Learner.names, (sums / count).tolist())),
                           "seconds": time.perf_counter() - started,
                           # CPU time of this process: on a shared machine it is what an idle core would take
                           "cpu_seconds": time.process_time() - cpu_started})
            sums.zero_()
            count = 0
            if progress:
                progress(step, config.steps)
    return Trained(learner.policy, norm, curves, time.perf_counter() - started, config, learner.critic,
                   config.prior_epsilon if with_prior else None)




def write_curves(curves: list[dict], stem: Path) -> tuple[Path, Path]:
    """Training curves as STEM.curves.csv and STEM.curves.png (both Q losses, mean Q, entropy, alpha)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..files import write_text

    csv_path, png_path = Path(f"{stem}.curves.csv"), Path(f"{stem}.curves.png")
    text = io.StringIO()
    w = csv.DictWriter(text, fieldnames=list(curves[0]))
    w.writeheader()
    w.writerows(curves)
    write_text(csv_path, text.getvalue())
    step = [c["step"] for c in curves]
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.3))
    axes[0].semilogy(step, [c["q1_loss"] for c in curves], label="Q1")
    axes[0].semilogy(step, [c["q2_loss"] for c in curves], label="Q2")
    axes[0].set_title("critic losses")
    axes[0].legend()
    axes[1].plot(step, [c["mean_q"] for c in curves])
    axes[1].set_title("mean Q(s, a_data)")
    axes[2].plot(step, [c["entropy"] for c in curves])
    axes[2].axhline(math.log(N_ACTIONS), color="grey", ls=":", label="log 4")
    axes[2].set_title("policy entropy")
    axes[2].legend()
    axes[3].semilogy(step, [c["alpha"] for c in curves])
    axes[3].set_title("alpha")
    for ax in axes:
        ax.set_xlabel("gradient step")
    fig.tight_layout()
    tmp = png_path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(png_path)
    return csv_path, png_path
