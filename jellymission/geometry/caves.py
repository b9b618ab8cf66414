"""Seeded random caves: a tree of straight corridors, optionally with one loop, buffered into a polygon."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon

from ..scales import D0


@dataclass(frozen=True)
class RandomCave:
    polygon: Polygon
    start: tuple[float, float]
    domain: tuple[float, float, float, float]


def random_cave(
    seed: int | np.random.Generator,
    size: float = 2.4,
    corridors: int = 6,
    half_width: tuple[float, float] = (1.25 * D0, 1.6 * D0),
    length: tuple[float, float] = (3 * D0, 7 * D0),
    wall: float = D0,
    loop: bool = False,
    attempts: int = 400,
) -> RandomCave:
    """A cave of `corridors` straight corridors in a `size` x `size` domain, the swimmer at the first node.

    Corridors that do not share a node keep `wall` of rock between them, and corridors meeting at a node
    differ by at least 60 degrees, so that the cave has no slits the swimmer could not see into.
    """
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    w = rng.uniform(*half_width)
    margin = w + wall
    nodes = [np.array([margin + 2 * D0, margin + 2 * D0]) + rng.uniform(0, size / 4, 2)]
    edges: list[tuple[int, int]] = []

    def fits(a: np.ndarray, b: np.ndarray, ends: tuple[int, ...]) -> bool:
        if np.any(b < margin) or np.any(b > size - margin):
            return False
        segment = LineString([a, b])
        for i, j in edges:
            if i in ends or j in ends:
                continue
            if segment.distance(LineString([nodes[i], nodes[j]])) < 2 * w + wall:
                return False
        for i, j in edges:
            if i in ends or j in ends:
                shared = i if i in ends else j
                other = nodes[j if shared == i else i]
                own = b if np.allclose(nodes[shared], a) else a
                u, v = other - nodes[shared], own - nodes[shared]
                cosine = u @ v / (np.linalg.norm(u) * np.linalg.norm(v))
                if cosine > 0.5:
                    return False
        return all(np.linalg.norm(b - n) >= 2 * w + wall for k, n in enumerate(nodes) if k not in ends)

    for _ in range(attempts):
        if len(edges) == corridors:
            break
        parent = int(rng.integers(len(nodes)))
        angle = rng.uniform(0, 2 * np.pi)
        child = nodes[parent] + rng.uniform(*length) * np.array([np.cos(angle), np.sin(angle)])
        if fits(nodes[parent], child, (parent,)):
            nodes.append(child)
            edges.append((parent, len(nodes) - 1))
    if loop:
        adjacent = {frozenset(e) for e in edges}
        pairs = [(int(a), int(b)) for a in rng.permutation(len(nodes)) for b in range(len(nodes))
                 if a != b and frozenset((a, b)) not in adjacent
                 and length[0] <= np.linalg.norm(nodes[a] - nodes[b]) <= 1.5 * length[1]]
        closing = next((p for p in pairs if fits(nodes[p[0]], nodes[p[1]], p)), None)
        if closing is not None:
            edges.append(closing)
    lines = shapely.MultiLineString([[nodes[i], nodes[j]] for i, j in edges])
    polygon = shapely.simplify(lines.buffer(w, quad_segs=8), D0 / 200)
    return RandomCave(polygon, (float(nodes[0][0]), float(nodes[0][1])), (0.0, 0.0, size, size))
