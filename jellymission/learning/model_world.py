"""The period map's world: many bells swum at once through the learned map of one period, each along the
route of a course drawn from a suite's families (learning/dyna.py trains in it).

A course is a suite instance as the planner sees it with everything already seen: its route (the path
pulled taut, start to target) and its clearance (distance to the walls' cells and the box edge). The
route does not change while a bell swims it, where a mission's planner replans every decision from
what it has seen; the route state (controllers/route.py) is read the same way in both.

One step is one period. Each bell's stroke moves it by the prediction of one member of the map's
ensemble, drawn afresh every step (MBPO's way of letting the model's uncertainty show), and the
members' spread, in units of the map's output scatter, is the step's `disagreement`: dyna.py prices
it so that the policy is not drawn to where the map guesses. The map sees no walls; a bell whose
centre comes within `contact` of a wall or the box edge has touched it and its rollout ends there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..controllers.period_map import PeriodMap, features
from ..controllers.polyline import Polyline, gap_to_segment
from ..controllers.route import route_states
from ..errors import ConfigError
from ..planning import Navigator
from ..scales import D0
from .settings import Rewards


@dataclass
class Course:
    name: str
    route: Polyline
    clearance: object  # points (m, 2) -> distances (m,)
    start: np.ndarray
    heading: float  # radians


def course(mission) -> Course | None:
    """The course of a navigate mission (suites.schema.Suite.build); None when its target cannot be reached."""
    scene = mission.scene
    navigator = Navigator(scene.world, scene.start, scene.target, scene.navigation)
    navigator.maze.block(navigator.sensor.markers.points)  # everything seen: the route the planner ends with
    navigator.maze.observed[:] = True
    decision = navigator.plan(scene.start)
    if decision.route is None or len(decision.route) < 2:
        return None
    return Course(mission.spec.name, Polyline(decision.route), decision.clearance, scene.start.copy(), scene.heading)


def suite_courses(suite, families: list[str], first: int, count: int, progress=None) -> list[Course]:
    """The courses of `count` seeds from `first` of each navigate family of a suite (suites.schema.Suite)."""
    out = []
    for family in families:
        for seed in range(first, first + count):
            document = suite.mission(family, seed)
            if document.get("kind", "navigate") != "navigate":
                break
            made = course(suite.build(document))
            if made is not None:
                out.append(made)
            if progress:
                progress(len(out))
    return out





def period_reward(route: Polyline, along: np.ndarray, before: np.ndarray, after: np.ndarray, room: np.ndarray,
                  r: Rewards, touched: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One period's reward for bells that swam from `before` to `after` (n, 2) along `route` from arc length
    `along`, with `room` the clearance at `after`: the reward, the new arc length and how each ended (0 on,
    1 arrived, 2 touched). `touched` (bool per bell) replaces the centre's clearance test where the bell's
    own surface is known (in the fluid)."""
    travel = np.hypot(*(after - before).T)
    # the projection moves on by no more than the bell swam: off the route, the nearest point of a window
    # ahead is no progress (as in mpc's rollouts)
    ahead, off = route.project(after, along - D0, along + travel)
    new = np.minimum(ahead, along + travel)
    arrived = gap_to_segment(route.points[-1], before, after) <= r.reach
    new[arrived] = route.start[-1]
    touched = (room < r.contact) if touched is None else np.asarray(touched, bool)
    touched = touched & ~arrived
    reward = (r.progress * (new - along) - r.off * off - r.shy * np.maximum(r.berth - room, 0.0)) / D0
    reward -= r.time + r.contact_price * touched
    return reward, new, np.where(arrived, 1, np.where(touched, 2, 0))


class ModelWorld:
    """Bells on courses, stepped a period at a time through the map. State per bell: its course, the last
    `history` periods of motion and strokes, axis angle, centre and arc length on its route."""

    def __init__(self, model: PeriodMap, courses: list[Course], rewards: Rewards = Rewards()):
        if model.walls:  # its courses know their walls only as a clearance, not as the nearest point
            raise ConfigError("map: a period map with walls cannot step the model world yet; use a wall-blind map")
        self.model, self.courses, self.rewards = model, courses, rewards
        self.length = model.config.history

    def place(self, rng: np.random.Generator, motion: np.ndarray, past: np.ndarray, at_start: float = 0.25):
        """Put len(motion) bells (motion (n, H, 3), past (n, H), real histories) on random courses: a share
        `at_start` at the course's start and heading, the rest at a random point of the route, up to a d0
        off it, heading within 90 degrees of the route's direction. Returns the world's arrays."""
        n = len(motion)
        which = rng.integers(0, len(self.courses), n)
        centre, psi, along = np.zeros((n, 2)), np.zeros(n), np.zeros(n)
        for k in np.unique(which):
            c, idx = self.courses[k], np.flatnonzero(which == k)
            s = rng.uniform(0, max(c.route.start[-1] - 2 * D0, 0.0), len(idx))
            s[rng.random(len(idx)) < at_start] = 0.0
            tangent = c.route.at(s + 1e-3) - c.route.at(np.maximum(s - 1e-3, 0.0))
            angle = np.arctan2(tangent[:, 1], tangent[:, 0])
            normal = np.column_stack([-np.sin(angle), np.cos(angle)])
            offset = rng.uniform(-D0, D0, len(idx))
            xy = c.route.at(s) + offset[:, None] * normal
            room = c.clearance(xy)
            bad = room < 2 * self.rewards.contact  # too near a wall to start: on the route itself
            xy[bad] = c.route.at(s[bad])
            heading = angle + rng.uniform(-np.pi / 2, np.pi / 2, len(idx))
            first = s == 0.0
            xy[first], heading[first] = c.start, c.heading
            centre[idx], psi[idx], along[idx] = xy, heading, c.route.project(xy, s - D0, s + D0)[0]
        return {"course": which, "motion": motion.copy(), "past": past.astype(int).copy(), "psi": psi,
                "centre": centre, "along": along}

    def states(self, w: dict) -> np.ndarray:
        parts = []
        for k in np.unique(w["course"]):
            idx = np.flatnonzero(w["course"] == k)
            c = self.courses[k]
            past_end = w["along"][idx] >= c.route.start[-1]
            on = idx[~past_end]
            if len(on):
                parts.append((on, route_states(w["motion"][on], w["past"][on], w["psi"][on], w["centre"][on],
                                               w["along"][on], c.route, c.clearance)))
            # past the route's end a mission's planner routes the bell straight back to the target, from
            # where the bell is: its route state is read on that line, not on the course's last point
            for j in idx[past_end]:
                back = Polyline(np.array([w["centre"][j], c.route.points[-1]]))
                parts.append((np.array([j]), route_states(w["motion"][j:j + 1], w["past"][j:j + 1], w["psi"][j:j + 1],
                                                          w["centre"][j:j + 1], np.zeros(1), back, c.clearance)))
        out = np.zeros((len(w["course"]), parts[0][1].shape[1]))
        for idx, s in parts:
            out[idx] = s
        return out

    def step(self, w: dict, action: np.ndarray, rng: np.random.Generator, outcome: np.ndarray | None = None):
        """Swim one period with `action` (n,): the next world, reward, done (arrived or touched), the members'
        disagreement and why each ended (0 on, 1 arrived, 2 contact). `outcome` (n, 3), when given, is the
        period's motion instead of the map's (a real period, from the data)."""
        x = features(w["motion"], np.column_stack([w["past"], action]))
        members = self.model.members(x)
        disagreement = (members.std(axis=0) / self.model.y_std).mean(axis=1)
        step = members[rng.integers(0, len(members), len(x)), np.arange(len(x))] if outcome is None else outcome
        c, s = np.cos(w["psi"]), np.sin(w["psi"])
        before = w["centre"]
        centre = before + step[:, 1:2] * np.column_stack([c, s]) + step[:, 2:3] * np.column_stack([-s, c])
        r = self.rewards
        reward, ended = np.zeros(len(x)), np.zeros(len(x), dtype=int)
        along = w["along"].copy()
        for k in np.unique(w["course"]):
            idx = np.flatnonzero(w["course"] == k)
            room = self.courses[k].clearance(centre[idx])
            reward[idx], along[idx], ended[idx] = period_reward(self.courses[k].route, along[idx], before[idx],
                                                                centre[idx], room, r)
        nxt = {"course": w["course"], "motion": np.concatenate([w["motion"][:, 1:], step[:, None]], axis=1),
               "past": np.column_stack([w["past"][:, 1:], action]), "psi": w["psi"] + step[:, 0],
               "centre": centre, "along": along}
        return nxt, reward, ended > 0, disagreement, ended
