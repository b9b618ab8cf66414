"""The transparent rule controller `heading`: turn towards the pilot on theta - n Omega, else swim forward.

A rule on theta alone circles the target: a massless bell turns with the fluid it set turning, and the
memory of one stroke's turn lasts several periods (docs/swimmer.md). So the rule steers on the heading
error it will have after `lookahead` more decisions at the present rate of turn, theta - n Omega, with
Omega the axis rotation per decision, and turns only when that predicted error exceeds `threshold`.

Omega is averaged over the last period (four decisions). Within one stroke the axis wobbles by about
a degree per decision either way (the bell contracts unevenly under A1 and A2), and with n = 32 a
single decision's Omega swung the prediction by some 30 degrees and made the rule chatter A1, A2, A1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..swimmer.actions import Action
from ..swimmer.state import S, padded, states
from .base import Controller
from .settings import LOOKAHEAD, THRESHOLD_DEG  # the rule's threshold and lookahead, chosen on tuning layouts

WINDOW = 4  # decisions Omega is averaged over: one period


def rule_actions(rows: np.ndarray, target, threshold_deg: float = THRESHOLD_DEG,
                 lookahead: float = LOOKAHEAD) -> np.ndarray:
    """The rule's action after each row of an episode: entry k is what act(rows[:k + 1], target) picks
    (row 0 standing for its own predecessor, as at a reset). Learning uses it as a prior policy."""
    rows = np.asarray(rows, dtype=float)
    s = states(padded(rows), target, kind="baseline12")  # s[k]: the state after row k
    omega = s[:, S["omega"]]
    # Omega averaged as act() averages it: over the last WINDOW decisions, fewer at the start (with the
    # same sequential sums, so the two agree to the bit)
    mean = np.array([omega[max(k - WINDOW, 0) + 1:k + 1].mean() if k else 0.0 for k in range(len(rows))])
    return turn(s[:, S["theta"]] - lookahead * mean, threshold_deg)


def turn(error, threshold_deg: float) -> np.ndarray:
    """The rule on the predicted heading error (radians, any shape): left above the threshold, right below
    minus it, forward between."""
    threshold = np.radians(threshold_deg)
    return np.where(error > threshold, int(Action.LEFT), np.where(error < -threshold, int(Action.RIGHT),
                                                                  int(Action.FORWARD)))


@dataclass
class HeadingController(Controller):
    threshold_deg: float = THRESHOLD_DEG
    lookahead: float = LOOKAHEAD
    name: str = "heading"

    def __post_init__(self) -> None:
        if not (np.isfinite(self.threshold_deg) and 0 <= self.threshold_deg < 180):
            raise ConfigError(f"policy.threshold_deg: must lie in [0, 180), got {self.threshold_deg!r}")
        if not (np.isfinite(self.lookahead) and self.lookahead >= 0):
            raise ConfigError(f"policy.lookahead: must be >= 0 decisions, got {self.lookahead!r}")

    def predicted_error(self, rows: np.ndarray, target: np.ndarray) -> float:
        """theta - n Omega at the last row, radians (counter-clockwise positive: the target is to the left)."""
        rows = np.asarray(rows, dtype=float)
        if rows.ndim != 2 or len(rows) < 2:
            raise ValueError(f"the heading rule needs at least two rows, got shape {rows.shape}")
        recent = states(rows[-WINDOW - 1:], target, kind="baseline12")
        omega = recent[:, S["omega"]].mean()
        # not wrapped: a predicted overshoot past 180 degrees still means "damp this turn"
        return float(recent[-1, S["theta"]] - self.lookahead * omega)

    def act(self, rows: np.ndarray, target: np.ndarray, path=None, clearance=None) -> int:
        return int(turn(self.predicted_error(rows, target), self.threshold_deg))
