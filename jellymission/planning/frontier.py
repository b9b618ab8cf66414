"""Frontiers: observed free cells next to unknown cells, clustered and ranked by path cost against gain."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage, sparse
from scipy.sparse import csgraph

from .maze import SQRT2, Maze
from .settings import FrontierConfig

FOUR = ndimage.generate_binary_structure(2, 1)
EIGHT = ndimage.generate_binary_structure(2, 2)


@dataclass(frozen=True)
class Frontier:
    cells: np.ndarray  # flat indices of the cluster's cells
    goal: int  # the cluster's cheapest cell of those with the most clearance (FrontierConfig.goal_clearance)
    cost: float  # path cost to the goal, in cell steps

    @property
    def gain(self) -> int:
        return len(self.cells)


def frontier_cells(maze: Maze, unseen: np.ndarray | None = None) -> np.ndarray:
    """bool per cell: observed, not blocked, and 4-adjacent to an unknown cell; with `unseen` (the boundary
    points not yet seen, (n, 2)), only where that unknown cell can lead to one of them.

    4-adjacency matters: a blocked chain of wall cells is only 8-connected, so an interior cell can touch
    the unknown outside of a cave diagonally through the chain.

    What exploration maps is the boundary, and the swimmer sees a wall from R away but counts water as
    observed only within R less observe_margin. So a bend or a side pocket whose walls are all seen can
    still hold unknown water, sealed by the seen walls, and its frontier drew the swimmer on to look at
    what it had seen (20 random caves' previews: home 5% sooner without it). A pocket of unknown cells (4-connected)
    with no unseen boundary point within two cells has nothing left to show, and its edge is no frontier.
    Where a wall crosses a cell without a point in it (a corner's tip) the pocket leaks into the unknown
    outside the cave and stays a frontier, as without `unseen`.
    """
    shape = (maze.ny, maze.nx)
    unknown = maze.unknown.reshape(shape)
    if unseen is not None:
        pockets, _ = ndimage.label(unknown, structure=FOUR)
        near = np.zeros(maze.size, dtype=bool)
        near[maze.index(np.asarray(unseen, dtype=float).reshape(-1, 2))] = True
        # within two cells every way: an unseen point sits in a wall's cell, often blocked by a point seen
        # beside it, and at a corner the pocket it faces is only diagonal to that cell (a room's corner in
        # a team's test). Generous is safe: a pocket counted wrongly keeps its frontier, as without `unseen`
        near = ndimage.binary_dilation(near.reshape(shape), structure=EIGHT, iterations=2)
        worth = np.unique(pockets[near & unknown])
        unknown = np.isin(pockets, worth[worth > 0])
    free = (maze.observed & ~maze.blocked).reshape(shape)
    return (free & ndimage.binary_dilation(unknown, structure=FOUR)).ravel()


def path_costs(maze: Maze, source: int, passable: np.ndarray, cell_penalty: np.ndarray,
               predecessors: bool = False) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Cost (cell steps, same weights as A*) from `source` to every cell; inf where unreachable. With
    `predecessors`, also each cell's predecessor on its cheapest path (-9999 at the source and where
    unreachable)."""
    ok = passable.copy()
    ok[source] = True
    grid = ok.reshape(maze.ny, maze.nx)
    index = np.arange(maze.size).reshape(maze.ny, maze.nx)
    tails, heads, steps = [], [], []

    def link(a, b, valid, step):
        tails.append(a[valid]); heads.append(b[valid]); steps.append(np.full(int(valid.sum()), step))

    link(index[:, :-1], index[:, 1:], grid[:, :-1] & grid[:, 1:], 1.0)
    link(index[:-1, :], index[1:, :], grid[:-1, :] & grid[1:, :], 1.0)
    link(index[:-1, :-1], index[1:, 1:], grid[:-1, :-1] & grid[1:, 1:] & grid[:-1, 1:] & grid[1:, :-1], SQRT2)
    link(index[:-1, 1:], index[1:, :-1], grid[:-1, 1:] & grid[1:, :-1] & grid[:-1, :-1] & grid[1:, 1:], SQRT2)
    a, b, step = (np.concatenate(x) for x in (tails, heads, steps))
    # Both directions: the penalty belongs to the cell entered.
    rows = np.concatenate([a, b])
    cols = np.concatenate([b, a])
    weights = np.concatenate([step, step]) + cell_penalty[cols]
    graph = sparse.csr_matrix((weights, (rows, cols)), shape=(maze.size, maze.size))
    return csgraph.dijkstra(graph, directed=True, indices=source, return_predecessors=predecessors)


def way_out(predecessors: np.ndarray, goal: int, centres: np.ndarray, origin: np.ndarray, reach: float) -> np.ndarray | None:
    """The point where the cheapest path to `goal` (path_costs' predecessors) first leaves `reach` of `origin`,
    or its goal when it never does; None where the goal is unreachable or the origin's own cell."""
    cells = [goal]
    while predecessors[cells[-1]] >= 0:
        cells.append(int(predecessors[cells[-1]]))
    if len(cells) < 2:
        return None
    way = centres[cells[::-1]]
    beyond = np.flatnonzero(np.sum((way - origin) ** 2, axis=1) > reach * reach)
    return way[beyond[0]] if len(beyond) else way[-1]


def frontiers(maze: Maze, costs: np.ndarray, excluded: np.ndarray, goal_clearance: float = 0.0,
              is_frontier: np.ndarray | None = None) -> list[Frontier]:
    """Clusters (8-connected) of frontier cells (`is_frontier`, default frontier_cells(maze)) not excluded, each
    with its goal: the cheapest of its reachable cells whose clearance, capped at `goal_clearance`, is the
    cluster's largest."""
    mask = (frontier_cells(maze) if is_frontier is None else is_frontier) & ~excluded
    labels, count = ndimage.label(mask.reshape(maze.ny, maze.nx), structure=EIGHT)
    labels = labels.ravel()
    room = np.minimum(maze.clearance(), goal_clearance)
    found = []
    for label in range(1, count + 1):
        cells = np.flatnonzero(labels == label)
        reachable = np.isfinite(costs[cells])
        if reachable.any():
            open_ = cells[reachable & (room[cells] >= room[cells[reachable]].max() - 1e-9)]
            goal = int(open_[np.argmin(costs[open_])])
        else:
            goal = int(cells[0])
        found.append(Frontier(cells, goal, float(costs[goal])))
    return found


@dataclass(frozen=True)
class Claims:
    """Goal cells other bells of a team hold (coordinated exploration, Burgard et al. 2005)."""

    cells: tuple[int, ...]
    radius: float  # a cluster's gain is discounted within this distance of a claimed goal, domain units

    def __bool__(self) -> bool:
        return bool(self.cells)


def best(found: list[Frontier], config: FrontierConfig, claims: Claims | None = None,
         centres: np.ndarray | None = None) -> Frontier | None:
    """The reachable frontier with the lowest cost - gain_weight * gain.

    With claims (other bells' goals; `centres` the maze's cell centres) a cluster holding a claimed cell is
    not eligible, and a cluster's gain is discounted near the claimed goals: utility = gain_weight * gain *
    (1 - max P(d)), P(d) = max(0, 1 - d / claims.radius), d from the cluster's goal to a claimed goal."""
    reachable = [f for f in found if np.isfinite(f.cost)]
    if not claims:
        if not reachable:
            return None
        return min(reachable, key=lambda f: f.cost - config.gain_weight * f.gain)
    eligible = [f for f in reachable if not np.isin(claims.cells, f.cells).any()]
    if not eligible:
        return None
    return min(eligible, key=lambda f: score(f, config, claims, centres))


def score(f: Frontier, config: FrontierConfig, claims: Claims, centres: np.ndarray) -> float:
    """cost - utility of a frontier with claims (best): lower is better."""
    overlap = 0.0
    if claims.cells and claims.radius > 0:
        d = np.sqrt(np.sum((centres[list(claims.cells)] - centres[f.goal]) ** 2, axis=1))
        overlap = float(np.max(np.maximum(0.0, 1.0 - d / claims.radius)))
    return f.cost - config.gain_weight * f.gain * (1.0 - overlap)


def cluster_labels(maze: Maze, excluded: np.ndarray, is_frontier: np.ndarray | None = None) -> np.ndarray:
    """Label (int per cell, 0: none) of the frontier cluster each cell belongs to, as frontiers() clusters."""
    mask = (frontier_cells(maze) if is_frontier is None else is_frontier) & ~excluded
    labels, _ = ndimage.label(mask.reshape(maze.ny, maze.nx), structure=EIGHT)
    return labels.ravel()
