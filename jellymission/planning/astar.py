"""A* on the maze graph: cost = path length + L1 distance to the goal + a penalty near blocked cells."""

from __future__ import annotations

from collections.abc import Callable

import networkx as nx
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from ..scales import D0
from .maze import Maze


class CostConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    penalty_weight: float = Field(
        6.0, ge=0, description="A* cost of entering a cell next to a blocked one, in cell steps"
    )
    penalty_radius: float = Field(
        2 * D0, gt=0, description="clearance beyond which a cell costs no penalty, domain units (the wall-effect range, 2 d0)"
    )
    sight_clearance: float = Field(
        D0, ge=0, description="the line to the pilot keeps to cells at least this far from blocked ones, domain units"
    )
    route_clearance: float = Field(
        0.15, ge=0, description="the route pulled taut for path-following controllers keeps its legs to cells "
        "at least this far from blocked ones, domain units (1.5 d0)"
    )
    switch_margin: float = Field(
        0.3, ge=0, description="a new path replaces the one being followed only when it is this fraction cheaper"
    )


def penalty(maze: Maze, config: CostConfig) -> np.ndarray:
    """Per-cell penalty in cell steps: weight * (1 - clearance / radius)^2, zero beyond the radius."""
    closeness = np.clip(1.0 - maze.clearance() / config.penalty_radius, 0.0, 1.0)
    return config.penalty_weight * closeness**2


def edge_weight(passable: np.ndarray, cell_penalty: np.ndarray) -> Callable:
    """NetworkX weight function: step length plus the penalty of the cell entered; None hides the edge."""
    ok = passable.tolist()
    pen = cell_penalty.tolist()

    def weight(u: int, v: int, edge: dict) -> float | None:
        if not ok[v]:
            return None
        corners = edge["corners"]
        if corners is not None and not (ok[corners[0]] and ok[corners[1]]):
            return None
        return edge["step"] + pen[v]

    return weight


def path_cost(maze: Maze, path: list[int], passable: np.ndarray, cell_penalty: np.ndarray) -> float:
    """What astar() charges for `path` (its first cell free, as there), or inf when an edge is missing or hidden."""
    passable = passable.copy()
    passable[path[0]] = True
    weight = edge_weight(passable, cell_penalty)
    graph = maze.graph
    total = 0.0
    for u, v in zip(path[:-1], path[1:]):
        edge = graph.get_edge_data(u, v)
        w = None if edge is None else weight(u, v, edge)
        if w is None:
            return float("inf")
        total += w
    return total


def astar(maze: Maze, start: int, goal: int, passable: np.ndarray, cell_penalty: np.ndarray) -> list[int] | None:
    """Cells from start to goal (both included), or None when the passable cells do not connect them.

    The start and goal cells are always allowed: the swimmer is in the first, and the second is a point
    already known to be free (a target or a frontier), even when a wall point shares its cell.
    """
    passable = passable.copy()
    passable[[start, goal]] = True
    goal_row, goal_col = divmod(goal, maze.nx)
    width = maze.nx

    # The paper's L1 term: it overestimates diagonal paths, which makes the search greedier and faster.
    def l1(node: int, _goal: int) -> float:
        row, col = divmod(node, width)
        return abs(row - goal_row) + abs(col - goal_col)

    try:
        return nx.astar_path(maze.graph, start, goal, heuristic=l1, weight=edge_weight(passable, cell_penalty))
    except nx.NetworkXNoPath:
        return None
