"""The four actions (F1, F2) of the paper and the quarter-period regulation of the authors' code."""

from __future__ import annotations

from enum import IntEnum

import numpy as np

from ..errors import ConfigError


class Action(IntEnum):
    FORWARD = 0  # A0
    RIGHT = 1  # A1: larger force on the right muscle
    LEFT = 2  # A2: larger force on the left muscle
    DRIFT = 3  # A3

    @classmethod
    def parse(cls, name: str | int) -> "Action":
        key = str(name).upper().removeprefix("A")
        if key.isdigit() and int(key) in cls._value2member_map_:
            return cls(int(key))
        raise ConfigError(f"action: must be one of A0, A1, A2, A3, got {name!r}")


FORCES = {
    Action.FORWARD: (0.003, 0.003),
    Action.RIGHT: (0.001, 0.003),
    Action.LEFT: (0.003, 0.001),
    Action.DRIFT: (0.0, 0.0),
}

N_ACTIONS = len(Action)
# the mirror image of each action, as an index array: A1 (right) and A2 (left) exchange
MIRROR = np.array([Action.FORWARD, Action.LEFT, Action.RIGHT, Action.DRIFT], dtype=int)


def regulate(chosen: Action, quarter: int, previous: Action | None) -> Action:
    """The action actually applied in `quarter` (0..3 within the period).

    In quarters 1 and 3 the choice is overridden: the swimmer keeps swimming forward if it
    was, and drifts otherwise, so that every stroke other than a forward one is followed
    by a glide (the authors' rule; it halves the decision space the policy must learn).
    """
    if quarter in (1, 3):
        return Action.FORWARD if previous == Action.FORWARD else Action.DRIFT
    return chosen
