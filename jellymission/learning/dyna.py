"""Model-based discrete SAC (Dyna, in the manner of MBPO): the SAC of sac.py trained on short rollouts of the
period map, branched from real states, with the map's disagreement priced.

Why. Offline SAC on the campaigns' 17k real decisions never beat the heading rule (docs/history.md):
about one decision in four is a choice, and the data hold some 4k of them, few for a critic. The period
map fitted to the same data predicts a period's turn with R^2 0.98, so it can make as many periods as
the policy needs. Its errors grow with distance from the data, and a policy trained in it learns to
seek them; MBPO's answers are kept: rollouts are short and start from real histories, each step moves
by one ensemble member drawn at random, and the members' spread is a price (MOPO).

The loop, top to bottom:
  1. courses: suite instances with their routes and clearances (model_world.course), from seeds that
     belong to none of the suite's splits;
  2. real histories: every period of the datasets (and its mirror image) with the three before it;
  3. each round, `bells` rollouts start from real histories placed on courses. Their first period is the
     real one that followed the history, with its logged stroke (a real transition); then `rollout`
     periods of the policy's sampled strokes through the map (model transitions);
  4. after each period, gradient steps on batches that mix `real_share` real transitions with model ones,
     `updates` per thousand simulated periods;
  5. every `eval_every` rounds, the greedy policy swims each course from its start in the map (success
     and periods), the learning curve.

The policy reads the route state (controllers/route.py) and acts once a period; gamma is per period.
With `prior` it is learned on top of the heading rule on the route (route.rule, read from the state):
its logits are log pi0 + net(s) and SAC's entropy bonus becomes -alpha KL(pi || pi0) (sac.py, "Prior").
"""

from __future__ import annotations

import time

import numpy as np
import torch
from torch.nn import functional as F

from ..controllers.networks import prior_logits
from ..controllers.period_map import PeriodMap, history, mirror_periods, periods
from ..controllers.route import history_length, rule
from .model_world import Course, ModelWorld, Rewards
from .sac import Learner, Normaliser, _deterministic
from .settings import DynaConfig, RouteSAC, SACConfig


def real_windows(episodes: list[np.ndarray], length: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every period of every episode and its mirror image with the `length` before it: motion (n, H, 3),
    strokes (n, H), the period's stroke (n,) and its motion (n, 3)."""
    motion, past, action, outcome = [], [], [], []
    for table in (periods(rows) for rows in episodes):
        for image in (table, mirror_periods(table)) if len(table) else ():
            for j in range(len(image)):
                m, p = history(image, j, length)
                motion.append(m)
                past.append(p)
                action.append(int(image[j, 3]))
                outcome.append(image[j, :3])
    return np.array(motion), np.array(past, dtype=int), np.array(action, dtype=int), np.array(outcome)


class Buffer:
    """A ring of transitions: normalised state, action, reward, next state, ended, and the rule's stroke at
    both states (the prior's)."""

    fields = ("s", "a", "r", "s2", "d", "p", "p2")

    def __init__(self, size: int, dim: int):
        self.s, self.s2 = np.zeros((size, dim), np.float32), np.zeros((size, dim), np.float32)
        self.a, self.r, self.d = np.zeros(size, np.int64), np.zeros(size, np.float32), np.zeros(size, bool)
        self.p, self.p2 = np.zeros(size, np.int64), np.zeros(size, np.int64)
        self.size, self.n, self.head = size, 0, 0

    def add(self, *values) -> None:
        m = min(len(values[0]), self.size)
        at = (self.head + np.arange(m)) % self.size
        for name, v in zip(self.fields, values):
            getattr(self, name)[at] = v[-m:]
        self.head, self.n = (self.head + m) % self.size, min(self.n + m, self.size)

    def sample(self, rng: np.random.Generator, count: int) -> list[np.ndarray]:
        idx = rng.integers(0, self.n, count)
        return [getattr(self, name)[idx] for name in self.fields]


def the_rule(s: np.ndarray) -> np.ndarray:
    """The heading rule's strokes at raw route states: the prior unless another is given."""
    return rule(s, history_length(s.shape[1]))


def _logits(policy, norm: Normaliser, s: np.ndarray, epsilon: float | None, prior=the_rule) -> torch.Tensor:
    """The policy's logits, with log pi0 of the prior's stroke added under a prior; policy None: the prior alone."""
    if policy is None:
        return prior_logits(prior(s), 0.1)
    with torch.no_grad():
        logits = policy(torch.as_tensor(norm(s), dtype=torch.float32))
    if epsilon is not None:
        logits = logits + prior_logits(prior(s), epsilon)
    return logits


def _act(policy, norm: Normaliser, s: np.ndarray, rng: np.random.Generator | None, epsilon: float | None = None,
         prior=the_rule):
    """Strokes sampled from the policy (greedy when rng is None); epsilon: the prior's, None without one."""
    logits = _logits(policy, norm, s, epsilon, prior)
    if rng is None:
        return logits.argmax(-1).numpy()
    p = F.softmax(logits, -1).double().numpy()
    return (p.cumsum(1) > rng.random((len(s), 1))).argmax(1)


def evaluate_in_map(world: ModelWorld, act, rng: np.random.Generator, periods_: int, start_motion: np.ndarray,
                    start_past: np.ndarray) -> dict:
    """A controller (`act(world arrays, states) -> strokes`) from each course's start, the bell at rest as a
    mission starts: share arrived, share touched, mean periods of those arrived."""
    n = len(world.courses)
    w = world.place(rng, np.repeat(start_motion[None], n, 0), np.repeat(start_past[None], n, 0), at_start=1.0)
    w["course"] = np.arange(n)
    for k, c in enumerate(world.courses):
        w["centre"][k], w["psi"][k], w["along"][k] = c.start, c.heading, 0.0
    ended, arrived_at = np.zeros(n, int), np.full(n, np.nan)
    for t in range(periods_):
        live = np.flatnonzero(ended == 0)
        if not len(live):
            break
        sub = {k: v[live] for k, v in w.items()}
        nxt, _, _, _, why = world.step(sub, act(sub, world.states(sub)), rng)
        for k, v in nxt.items():
            w[k][live] = v
        ended[live] = why
        arrived_at[live[why == 1]] = t + 1
    return {"arrived": float(np.mean(ended == 1)), "touched": float(np.mean(ended == 2)),
            "periods_arrived_mean": float(np.nanmean(arrived_at)) if (ended == 1).any() else None}


class Dyna:
    """The loop above as an object, so that it can go on: `run(periods)` swims that many more simulated periods,
    training as it goes; `extra` (a Buffer, with its share of each batch) mixes in transitions from elsewhere
    (the fluid's, when fine-tuning). A learner given is trained on, with its normaliser."""

    def __init__(self, model: PeriodMap, courses: list[Course], episodes: list[np.ndarray],
                 config: DynaConfig = DynaConfig(), sac: SACConfig = RouteSAC(),
                 rewards: Rewards = Rewards(), learner: Learner | None = None, norm: Normaliser | None = None,
                 prior=the_rule):
        self.config, self.sac, self.rewards, self.prior = config, sac, rewards, prior
        _deterministic(sac)  # torch seeded, single-threaded and deterministic; numpy draws the batches
        self.rng = np.random.default_rng(config.seed)
        self.world = ModelWorld(model, courses, rewards)
        self.motion, self.past, self.action, self.outcome = real_windows(episodes, model.config.history)
        self.rest = history(np.zeros((0, 4)), 0, model.config.history)
        if norm is None:  # from states of bells placed on the courses (no policy involved)
            probe = self.world.place(self.rng, *(v[self.rng.integers(0, len(self.motion), 4096)]
                                                 for v in (self.motion, self.past)), config.at_start)
            norm = Normaliser.fit(self.world.states(probe))
        self.norm, dim = norm, len(norm.mean)
        self.epsilon = sac.prior_epsilon if config.prior else None
        self.learner = learner or Learner(sac, dim, norm, with_prior=config.prior)
        self.real, self.simulated = Buffer(config.buffer, dim), Buffer(config.buffer, dim)
        self.curves, self.made, self.steps, self.rounds, self.owed = [], 0, 0, 0, 0.0
        self.sums, self.count = torch.zeros(len(Learner.names)), 0

    def evaluate(self, policy="own") -> dict:
        """The greedy policy in the map (None: its prior alone)."""
        policy = self.learner.policy if policy == "own" else policy
        epsilon = None if policy is None else self.epsilon
        return evaluate_in_map(self.world, lambda w, s: _act(policy, self.norm, s, None, epsilon, self.prior),
                               np.random.default_rng(self.config.seed + 1), self.config.eval_periods, *self.rest)

    def _update(self, extra: Buffer | None, extra_share: float) -> None:
        sac, config = self.sac, self.config
        n_real = int(round(sac.batch * config.real_share)) if self.real.n else 0
        n_extra = int(round(sac.batch * extra_share)) if extra is not None and extra.n else 0
        batch = self.simulated.sample(self.rng, sac.batch - n_real - n_extra)
        for source, n in ((self.real, n_real), (extra, n_extra)):
            if n:
                batch = [np.concatenate([x, y]) for x, y in zip(batch, source.sample(self.rng, n))]
        t = dict(zip(Buffer.fields, (torch.as_tensor(v) for v in batch)))
        disc = sac.gamma * (~t["d"]).float()
        lp0, lp02 = ((prior_logits(t["p"], self.epsilon), prior_logits(t["p2"], self.epsilon)) if config.prior
                     else (0.0, 0.0))
        self.sums += self.learner.update(t["s"], t["a"], t["r"], t["s2"], disc, lp0, lp02)
        self.count += 1
        self.steps += 1

    def run(self, periods: int, extra: Buffer | None = None, extra_share: float = 0.0, progress=None) -> None:
        config, world, rng, norm = self.config, self.world, self.rng, self.norm
        goal = self.made + periods
        started, cpu_started = time.perf_counter(), time.process_time()
        while self.made < goal:
            # a round: real first periods, then the policy through the map
            pick = rng.integers(0, len(self.motion), config.bells)
            w = world.place(rng, self.motion[pick], self.past[pick], config.at_start)
            s = world.states(w)
            w2, r, done, _, _ = world.step(w, self.action[pick], rng, outcome=self.outcome[pick])
            s2 = world.states(w2)
            self.real.add(norm(s), self.action[pick], r, norm(s2), done, self.prior(s), self.prior(s2))
            w, s = {k: v[~done] for k, v in w2.items()}, s2[~done]
            for _ in range(config.rollout):
                if not len(s):
                    break
                a = _act(self.learner.policy, norm, s, rng, self.epsilon, self.prior)
                w2, r, done, spread, _ = world.step(w, a, rng)
                s2 = world.states(w2)
                self.simulated.add(norm(s), a, r - config.disagreement_price * spread, norm(s2), done,
                                   self.prior(s), self.prior(s2))
                self.made += len(s)
                self.owed += config.updates * len(s) / 1000
                while self.owed >= 1:
                    self.owed -= 1
                    self._update(extra, extra_share)
                keep = ~done
                w, s = {k: v[keep] for k, v in w2.items()}, s2[keep]
            self.rounds += 1
            if self.rounds % config.eval_every == 0 or self.made >= goal:
                self.curves.append({"simulated": self.made, "gradient_steps": self.steps, **self.evaluate(),
                                    **dict(zip(Learner.names, (self.sums / max(self.count, 1)).tolist())),
                                    "seconds": time.perf_counter() - started,
                                    "cpu_seconds": time.process_time() - cpu_started})
                self.sums.zero_()
                self.count = 0
            if progress:
                progress(min(self.made, goal), goal)


def train(model: PeriodMap, courses: list[Course], episodes: list[np.ndarray], config: DynaConfig = DynaConfig(),
          sac: SACConfig = RouteSAC(), rewards: Rewards = Rewards(),
          progress=None, prior=the_rule) -> dict:
    """Train a route policy on top of `prior` (raw route states -> strokes); returns its network, critics,
    normaliser, learning curve and counts."""
    started, cpu_started = time.perf_counter(), time.process_time()
    dyna = Dyna(model, courses, episodes, config, sac, rewards, prior=prior)
    baseline = dyna.evaluate(None)
    dyna.run(config.simulated, progress=progress)
    return {"policy": dyna.learner.policy, "learner": dyna.learner, "normaliser": dyna.norm, "curves": dyna.curves,
            "simulated": dyna.made, "gradient_steps": dyna.steps, "real_transitions": dyna.real.n,
            "real_windows": len(dyna.motion), "courses": [c.name for c in courses],
            "seconds": time.perf_counter() - started, "cpu_seconds": time.process_time() - cpu_started,
            "config": config.model_dump(), "sac": sac.model_dump(), "rewards": rewards.model_dump(), "prior_epsilon": dyna.epsilon,
            "prior_in_map": baseline}
