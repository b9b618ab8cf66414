"""The maze: the domain cut into cells of d0/2, each blocked (holds a seen boundary point), observed or unknown."""

from __future__ import annotations

from functools import lru_cache

import networkx as nx
import numpy as np
from scipy import ndimage

from .settings import MazeConfig

Bounds = tuple[float, float, float, float]
SQRT2 = float(np.sqrt(2.0))


class Maze:
    """Cells are numbered row-major, flat index = row * nx + col, row along y."""

    def __init__(self, bounds: Bounds, config: MazeConfig = MazeConfig()):
        self.config = config
        self.cell = config.cell
        self.origin = np.array(bounds[:2], dtype=float)
        self.nx = max(1, int(np.ceil((bounds[2] - bounds[0]) / self.cell - 1e-9)))
        self.ny = max(1, int(np.ceil((bounds[3] - bounds[1]) / self.cell - 1e-9)))
        self.size = self.nx * self.ny
        self.blocked = np.zeros(self.size, dtype=bool)
        self.observed = np.zeros(self.size, dtype=bool)
        rows, cols = np.divmod(np.arange(self.size), self.nx)
        self.centres = self.origin + (np.column_stack([cols, rows]) + 0.5) * self.cell
        self._clearance: np.ndarray | None = None

    @property
    def graph(self) -> nx.Graph:
        return grid_graph(self.ny, self.nx)

    def index(self, xy: np.ndarray) -> np.ndarray:
        """Flat cell index of each point (points outside the domain go to the nearest edge cell)."""
        ij = np.floor((np.asarray(xy, dtype=float) - self.origin) / self.cell).astype(np.int64)
        col = np.clip(ij[..., 0], 0, self.nx - 1)
        row = np.clip(ij[..., 1], 0, self.ny - 1)
        return row * self.nx + col

    def within(self, xy: np.ndarray, radius: float) -> np.ndarray:
        """Flat indices of the cells whose centre lies within `radius` of xy."""
        reach = int(np.ceil(radius / self.cell)) + 1
        col, row = np.floor((np.asarray(xy) - self.origin) / self.cell).astype(np.int64)
        cols = np.arange(max(col - reach, 0), min(col + reach + 1, self.nx))
        rows = np.arange(max(row - reach, 0), min(row + reach + 1, self.ny))
        flat = (rows[:, None] * self.nx + cols[None, :]).ravel()
        near = np.sum((self.centres[flat] - xy) ** 2, axis=1) <= radius * radius
        return flat[near]

    def block(self, points: np.ndarray) -> None:
        if len(points):
            self.blocked[self.index(points)] = True
            self._clearance = None

    def observe(self, cells: np.ndarray) -> None:
        self.observed[cells] = True

    @property
    def unknown(self) -> np.ndarray:
        return ~self.observed & ~self.blocked

    def passable(self, unknown_free: bool) -> np.ndarray:
        """Cells a path may use: not blocked, and observed unless unknown space counts as free."""
        return ~self.blocked if unknown_free else self.observed & ~self.blocked

    def clearance(self) -> np.ndarray:
        """Distance (world units) from each cell centre to the nearest blocked cell centre; inf when none."""
        if self._clearance is None:
            if self.blocked.any():
                grid = ~self.blocked.reshape(self.ny, self.nx)
                self._clearance = ndimage.distance_transform_edt(grid).ravel() * self.cell
            else:
                self._clearance = np.full(self.size, np.inf)
        return self._clearance


@lru_cache(maxsize=8)
def grid_graph(ny: int, nx_: int) -> nx.Graph:
    """8-connected grid graph; edges carry their length in cells and, for diagonals, the two corner cells
    that must both be free so that a path never squeezes between two diagonal blocked cells."""
    index = np.arange(ny * nx_).reshape(ny, nx_)
    graph = nx.Graph()
    graph.add_nodes_from(range(ny * nx_))
    for a, b in ((index[:, :-1], index[:, 1:]), (index[:-1, :], index[1:, :])):
        graph.add_edges_from(zip(a.ravel().tolist(), b.ravel().tolist()), step=1.0, corners=None)
    # Down-right diagonal (r, c) - (r+1, c+1): corners (r, c+1) and (r+1, c); down-left likewise.
    for a, b, c1, c2 in (
        (index[:-1, :-1], index[1:, 1:], index[:-1, 1:], index[1:, :-1]),
        (index[:-1, 1:], index[1:, :-1], index[:-1, :-1], index[1:, 1:]),
    ):
        graph.add_edges_from(
            (u, v, {"step": SQRT2, "corners": (p, q)})
            for u, v, p, q in zip(a.ravel().tolist(), b.ravel().tolist(), c1.ravel().tolist(), c2.ravel().tolist())
        )
    return graph
