"""Augmentation from raw rows, never from states: target relabelling, the left-right mirror, and the
transitions (state, action, reward, next state, done) that offline learning reads.

Relabelling (the authors' scheme): a target is a point of the episode's path (the centre at a row
drawn uniformly) shifted by a uniform offset in [-0.5, 0.5]^2; the state and reward of every
row are recomputed for it, and the episode ends at the first row closer than 0.03 to it.

Pilot view (an option, not the authors'): the controller never meets a far target, only the pilot
the planner puts on its path, at most `pilot_radius` (4 d0) away and moving on as the swimmer swims.
With a pilot radius the state and reward see the target through such a pilot, c + min(d, R) u
(u the unit vector to the target): theta and the progress are the target's, d is capped at R.
Targets are then drawn over a wider square, so that most states see a pilot at the cap and the last
few d0 are the approach to a target that stays put, as in a mission.

Rotation (an option): the episode turned about the origin by a random angle per (episode, target);
positions and the force vectors turn, torques and everything else stay. The physics is rotation
invariant but the grid is not, so a rotated episode differs from what the solver would give by the
grid's anisotropy (small at d0/16, unlike the mirror, which is exact). It spreads the data's few
hundred headings over all of them, which the world-frame key points and velocity need.

Mirror: reflection x -> -x (about the line x = 0: exact in floating point, so mirroring twice gives
the same bits; states use only differences, so where the line lies does not matter). The
bell's left and right tips swap, A1 and A2 swap, and Fx and M change sign in both sensors. The
solver's grid is mirror symmetric, so a mirrored episode is an episode the solver could have
produced (tests check this on the real solver).

Transitions whose action cannot matter (with the pull stroke and regulation: decisions taken in
quarters 1, 2 and 3) are flagged `free`, so the learner can credit them to every action.

Prior (an option): the `heading` rule's action at every state and next state, computed from the
(relabelled, mirrored, turned) rows as the rule would see them, for a learner that stays close to
the rule where the data gives no reason to leave it (sac.py, "Prior").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..swimmer.actions import MIRROR
from ..swimmer.state import COL, RewardConstants, S, padded, rewards, states
from .settings import Augmentation

RELABEL_HALF_WIDTH = 0.5
_POSITIONS = (("centre_x", "centre_y"), ("apex_x", "apex_y"), ("left_x", "left_y"), ("right_x", "right_y"),
              ("lag_fx", "lag_fy"), ("skin_fx", "skin_fy"))


def mirror_rows(rows: np.ndarray, about: float = 0.0) -> np.ndarray:
    """The rows of the mirror-image episode (reflection about the line x = about)."""
    rows = np.asarray(rows, float)
    a = float(about)
    out = rows.copy()
    for name in ("apex_x", "centre_x"):
        out[:, COL[name]] = 2 * a - rows[:, COL[name]]
    out[:, COL["left_x"]], out[:, COL["left_y"]] = 2 * a - rows[:, COL["right_x"]], rows[:, COL["right_y"]]
    out[:, COL["right_x"]], out[:, COL["right_y"]] = 2 * a - rows[:, COL["left_x"]], rows[:, COL["left_y"]]
    for name in ("lag_fx", "lag_m", "skin_fx", "skin_m"):
        out[:, COL[name]] = -rows[:, COL[name]]
    for name in ("action", "chosen"):
        out[:, COL[name]] = MIRROR[rows[:, COL[name]].astype(int)]
    return out


def mirror_point(point, about: float = 0.0) -> np.ndarray:
    p = np.array(point, float)
    p[..., 0] = 2 * about - p[..., 0]
    return p


def rotate_rows(rows: np.ndarray, angle: float) -> np.ndarray:
    """The rows of the episode turned counter-clockwise by `angle` about the origin."""
    rows = np.asarray(rows, float)
    c, s = np.cos(angle), np.sin(angle)
    out = rows.copy()
    for x, y in _POSITIONS:
        out[:, COL[x]] = c * rows[:, COL[x]] - s * rows[:, COL[y]]
        out[:, COL[y]] = s * rows[:, COL[x]] + c * rows[:, COL[y]]
    return out


def rotate_point(point, angle: float) -> np.ndarray:
    p = np.asarray(point, float)
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * p[..., 0] - s * p[..., 1], s * p[..., 0] + c * p[..., 1]], axis=-1)




def relabel_targets(rows: np.ndarray, n: int, rng: np.random.Generator,
                    half_width: float = RELABEL_HALF_WIDTH) -> np.ndarray:
    """n targets about the episode's path: a row's centre, drawn uniformly, plus U[-w, w]^2."""
    centres = rows[:, [COL["centre_x"], COL["centre_y"]]]
    return centres[rng.integers(0, len(rows), n)] + rng.uniform(-half_width, half_width, (n, 2))





@dataclass
class Transitions:
    s: np.ndarray  # (N, obs) float64
    a: np.ndarray  # (N,) int64: the action asked for
    r: np.ndarray  # (N,)
    s2: np.ndarray  # (N, obs)
    done: np.ndarray  # (N,) bool: the target was reached
    free: np.ndarray  # (N,) bool: the action taken could not change what followed
    steps: np.ndarray | None = None  # (N,) int: decisions from s to s2 (r is their discounted sum); 1 if None
    prior: np.ndarray | None = None  # (N,) int: the prior rule's action at s (Augmentation.prior)
    prior2: np.ndarray | None = None  # (N,) int: and at s2

    def __post_init__(self):
        if self.steps is None:
            self.steps = np.ones(len(self.a), np.int64)

    def __len__(self) -> int:
        return len(self.a)


def free_actions(rows: np.ndarray, stroke: str = "pull", regulation: bool = True) -> np.ndarray:
    """Per decision (rows[1:]): True where the action asked for cannot change the swimmer."""
    quarter = rows[1:, COL["quarter"]].astype(int)
    free = np.zeros(len(quarter), bool)
    if regulation:
        free |= np.isin(quarter, (1, 3))
    if stroke == "pull":  # muscles are slack in the second half period whatever is asked
        free |= np.isin(quarter, (2, 3))
    return free


def episode_transitions(rows: np.ndarray, target, kind: str, sensor: str,
                        constants: RewardConstants = RewardConstants(), stroke: str = "pull",
                        regulation: bool = True, pilot_radius: float | None = None,
                        prior: str | None = None) -> Transitions:
    """The transitions of one episode towards one target, cut at the first arrival."""
    s_all = states(padded(rows), target, kind, sensor)
    r, done = rewards(rows, target, constants)
    if pilot_radius is not None:
        d = s_all[1:, S["d"]].copy()  # the uncapped distance of rows[1:], where the rewards are
        r = r + constants.b * (d - np.minimum(d, pilot_radius))
        s_all[:, S["d"]] = np.minimum(s_all[:, S["d"]], pilot_radius)
    n = len(r)
    if done.any():
        n = int(np.argmax(done)) + 1
    rule = None
    if prior is not None:
        if prior != "heading":
            raise ConfigError(f"prior: the only prior policy is 'heading', got {prior!r}")
        from ..controllers.heading import rule_actions

        rule = rule_actions(rows, target).astype(np.int64)
    return Transitions(s_all[:n], rows[1:n + 1, COL["chosen"]].astype(np.int64), r[:n], s_all[1:n + 1],
                       done[:n], free_actions(rows, stroke, regulation)[:n],
                       None, None if rule is None else rule[:n], None if rule is None else rule[1:n + 1])


def segments(episodes: list[np.ndarray], kind: str, sensor: str, aug: Augmentation = Augmentation(),
             constants: RewardConstants = RewardConstants(), stroke: str = "pull", regulation: bool = True):
    """The transitions of each (episode, target), and of its mirror image, one segment at a time."""
    rng = np.random.default_rng(aug.seed)
    for rows in episodes:
        targets = relabel_targets(rows, aug.relabels, rng, aug.half_width)
        variants = [(rows, t) for t in targets]
        if aug.mirror:
            mirrored = mirror_rows(rows)
            variants += [(mirrored, mirror_point(t)) for t in targets]
        for r, t in variants:
            if aug.rotate:
                angle = rng.uniform(-np.pi, np.pi)
                r, t = rotate_rows(r, angle), rotate_point(t, angle)
            part = episode_transitions(r, t, kind, sensor, constants, stroke, regulation, aug.pilot_radius, aug.prior)
            yield part


def build(episodes: list[np.ndarray], kind: str, sensor: str, aug: Augmentation = Augmentation(),
          constants: RewardConstants = RewardConstants(), stroke: str = "pull", regulation: bool = True
          ) -> Transitions:
    """All transitions of the episodes: `relabels` targets each, and each (episode, target) mirrored too,
    so N = relabels * (2 if mirror else 1) * decisions, less what arrival cuts off."""
    parts = list(segments(episodes, kind, sensor, aug, constants, stroke, regulation))
    fields = ("s", "a", "r", "s2", "done", "free", "steps") + (("prior", "prior2") if aug.prior else ())
    return Transitions(*(np.concatenate([getattr(p, f) for p in parts]) for f in fields))
