"""What every controller is: the swimmer's raw rows and the navigator's decision in, one action out."""

from __future__ import annotations

import numpy as np

from ..swimmer.state import history


class Controller:
    """Picks the next action (0..3, A0..A3) from the raw ROW_FIELDS rows so far and the pilot point.

    `rows` holds at least two rows, the first from Swimmer.record_now(), so that a state (which needs a
    per-decision difference) exists before the first decision (`choose` pads a lone first row).

    A controller keeps no hidden state between calls beyond what `reset()` clears, so that an episode
    resumed from its rows acts as an unbroken one. One that must (a sampling policy's random generator)
    overrides `state()` and `restore()`, which the episode's checkpoint saves and restores. One that
    follows the planner's whole path, not only its pilot, sets `follows_path = True` and is called as
    `act(rows, pilot, route, clearance, nearest)`: the navigator's path pulled taut, the distance from
    points to what the swimmer must keep off (what it has seen, the domain's edge), and the nearest
    seen boundary point to points.
    """

    name: str = "controller"
    follows_path: bool = False
    # keeps off the seen boundary by its distance to the wall itself (Decision.room), not to the maze's cells
    berth_to_boundary: bool = False

    def reset(self) -> None:
        """Forget the last episode (most controllers read everything from the rows and keep nothing)."""

    def act(self, rows: np.ndarray, target: np.ndarray, path: np.ndarray | None = None, clearance=None,
            nearest=None) -> int:
        raise NotImplementedError

    def state(self) -> dict[str, np.ndarray]:
        return {}

    def restore(self, state: dict[str, np.ndarray]) -> None:
        if state:
            raise ValueError(f"controller {self.name} keeps no state, but a checkpoint holds {sorted(state)}")

    def steer(self, rows, decision) -> int:
        """The action for a navigator decision: from the pilot, and the path where the controller follows it."""
        if self.follows_path:
            route = decision.path if decision.route is None else decision.route
            keep_off = decision.room if self.berth_to_boundary and decision.room is not None else decision.clearance
            return int(self.act(history(rows), decision.pilot, route, keep_off, decision.nearest))
        return int(self.act(history(rows), decision.pilot))
