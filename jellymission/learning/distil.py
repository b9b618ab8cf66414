"""mpc distilled into a route-state network (DAgger), in the period map's world: the prior that model-based
SAC (dyna.py) starts from instead of the heading rule.

Why. SAC in the map on top of the rule (the `route` policy) learned to round corners a little sooner, not
the two-period search that `mpc` makes at every choice, and stayed 2-3 T slower than `mpc` in the fluid
(docs/results.md). Started from a network that already chooses as `mpc` does, SAC's critics have
only to rank `mpc`'s mistakes. The network is cheap where `mpc` is not: one forward pass a choice against
17 plans rolled 24 periods through the map (some 20 ms).

The loop (Ross, Gordon and Bagnell's DAgger), top to bottom:
  1. courses and real histories as dyna.py has them;
  2. each round, `bells` bells placed on each of `courses` courses from real histories swim up to
     `periods` periods.
     At every period the teacher (`mpc` with the map in single precision, all bells of a course in one
     batch) labels each bell's route state; the bell swims the teacher's stroke with probability
     beta = `teacher_share` ** round, else the student's greedy one, so that later rounds visit the
     states the student's own mistakes lead to;
  3. after each round the student (controllers/networks.mlp on the route state) is fitted by cross
     entropy to every label so far and its mirror image;
  4. the student, the teacher and the rule swim each course from its start in the map.

The teacher in the map world differs from `mpc` in a mission in two ways, both small: its pilot is the
route point `pilot_radius` ahead (a mission's is the navigator's, in line of sight), and the route is the
course's, with everything seen, not one replanned from what has been seen.
"""

from __future__ import annotations

import time

import numpy as np
import torch
from torch.nn import functional as F

from ..controllers.mpc import MPCController
from ..controllers.networks import mlp
from ..controllers.period_map import PeriodMap, history
from ..controllers.route import mirror_route_states
from ..swimmer.actions import MIRROR, N_ACTIONS
from .dyna import _act, evaluate_in_map, real_windows, the_rule
from .model_world import Course, ModelWorld, Rewards
from .sac import Normaliser
from .settings import DistilConfig


def teach(world: ModelWorld, teacher: MPCController, w: dict) -> np.ndarray:
    """The teacher's stroke for every bell of the world arrays `w`, a batch per course."""
    strokes = np.zeros(len(w["course"]), dtype=int)
    for k in np.unique(w["course"]):
        idx = np.flatnonzero(w["course"] == k)
        c: Course = world.courses[k]
        pilot = c.route.at(w["along"][idx] + teacher.search.pilot_radius)
        strokes[idx] = teacher.choose_many(w["motion"][idx], w["past"][idx], w["psi"][idx], w["centre"][idx], pilot,
                                           c.route.points, c.clearance, along=w["along"][idx])
    return strokes


def distil(model: PeriodMap, teacher: MPCController, courses: list[Course], episodes: list[np.ndarray],
           config: DistilConfig = DistilConfig(), rewards: Rewards = Rewards(), progress=None) -> dict:
    """Fit a route-state network to the teacher's strokes; returns it, its normaliser, the rounds' record
    and the three controllers' records in the map. The world ends a bell's swim where SAC's will (`rewards`:
    contact and arrival), and the teacher counts a plan arrived within the same reach."""
    started = time.perf_counter()
    torch.manual_seed(config.seed)
    rng = np.random.default_rng(config.seed)
    world = ModelWorld(model, courses, rewards)
    fast = MPCController(model.single(), teacher.search.replace(reach=rewards.reach), teacher.name)
    length = model.config.history
    motion, past, _, _ = real_windows(episodes, length)
    states, labels, rounds = [], [], []
    student, norm, optimiser = None, None, None
    for k in range(config.rounds):
        drawn = ModelWorld(model, [courses[i] for i in rng.choice(len(courses), min(config.courses, len(courses)),
                                                                  replace=False)], rewards)
        n = config.bells * len(drawn.courses)
        pick = rng.integers(0, len(motion), n)
        w = drawn.place(rng, motion[pick], past[pick], config.at_start)
        beta = config.teacher_share ** k
        follows = rng.random(n) < beta  # per bell, for the whole round
        made = 0
        for _ in range(config.periods):
            if not len(w["course"]):
                break
            s = drawn.states(w)
            label = teach(drawn, fast, w)
            states.append(s)
            labels.append(label)
            made += len(s)
            stroke = label if student is None else np.where(follows, label, _act(student, norm, s, None))
            w, _, done, _, _ = drawn.step(w, stroke, rng)
            w, follows = {key: v[~done] for key, v in w.items()}, follows[~done]
        # the map, the teacher and the route state are left-right symmetric: each label's mirror image is free
        s_all = np.concatenate(states + [mirror_route_states(s, length) for s in states])
        y_all = np.concatenate(labels + [MIRROR[y] for y in labels])
        if student is None:
            norm = Normaliser.fit(s_all)
            student = mlp(s_all.shape[1], N_ACTIONS, config.hidden)
            optimiser = torch.optim.Adam(student.parameters(), lr=config.lr)
        loss = _fit(student, optimiser, norm(s_all), y_all, config, rng)
        with torch.no_grad():
            agree = float(np.mean(_act(student, norm, s_all, None) == y_all))
        rounds.append({"round": k, "teacher_share": beta, "labels": int(len(y_all)), "new_labels": made,
                       "loss": loss, "agreement": agree, "seconds": round(time.perf_counter() - started, 1)})
        if progress:
            progress(k + 1, config.rounds)
    rest = history(np.zeros((0, 4)), 0, length)
    erng = lambda: np.random.default_rng(config.seed + 1)  # noqa: E731  the same draws for each controller
    in_map = {"student": evaluate_in_map(world, lambda w, s: _act(student, norm, s, None), erng(),
                                         config.eval_periods, *rest),
              "teacher": evaluate_in_map(world, lambda w, s: teach(world, fast, w), erng(), config.eval_periods, *rest),
              "rule": evaluate_in_map(world, lambda w, s: the_rule(s), erng(), config.eval_periods, *rest)}
    return {"network": student, "normaliser": norm, "rounds": rounds, "in_map": in_map, "labels": int(len(y_all)),
            "seconds": time.perf_counter() - started, "config": config.model_dump()}


def _fit(net: torch.nn.Module, optimiser, z: np.ndarray, y: np.ndarray, config: DistilConfig,
         rng: np.random.Generator) -> float:
    """`epochs` passes of cross entropy over shuffled batches; the last pass's mean loss."""
    net.train()
    z, y = torch.as_tensor(z, dtype=torch.float32), torch.as_tensor(y, dtype=torch.int64)
    for _ in range(config.epochs):
        order = torch.as_tensor(rng.permutation(len(y)))
        total = 0.0
        for start in range(0, len(y), config.batch):
            idx = order[start:start + config.batch]
            loss = F.cross_entropy(net(z[idx]), y[idx])
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            total += float(loss.detach()) * len(idx)
    net.eval()
    return total / len(y)
