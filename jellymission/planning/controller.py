"""The interface every controller shares: the swimmer's raw records and the pilot point in, one action out."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Controller(Protocol):
    """Picks the next action (0..3, A0..A3) from the raw ROW_FIELDS rows so far and the current pilot point.

    `rows` holds at least two rows, the first from Swimmer.record_now(), so that a state (which needs a
    per-decision difference) exists before the first decision. A controller keeps no hidden state between
    calls beyond what `reset()` clears, so that a mission resumed from its rows acts as an unbroken one;
    one that must (a sampling policy's random generator) may add `state() -> dict[str, array]` and
    `restore(state)`, which a mission's checkpoint then saves and restores. One that follows the
    planner's whole path, not only its pilot, sets `follows_path = True` and is called as
    `act(rows, pilot, path, clearance)`, clearance giving the distance from points to what has been
    seen (controller_action does that).
    """

    name: str

    def reset(self) -> None: ...

    def act(self, rows: np.ndarray, target: np.ndarray) -> int: ...


def controller_rows(rows) -> np.ndarray:
    """The rows so far as a controller takes them, at least two: before the first decision the swimmer is
    at rest, and its first row stands for its own predecessor (zero velocity and rotation)."""
    return np.array(rows if len(rows) >= 2 else [rows[0], rows[0]])


def controller_action(controller: Controller, rows, decision) -> int:
    """The controller's action for a navigator decision: from the pilot, and the path where it follows it."""
    if getattr(controller, "follows_path", False):
        return controller.act(controller_rows(rows), decision.pilot, decision.path, decision.clearance)
    return controller.act(controller_rows(rows), decision.pilot)
