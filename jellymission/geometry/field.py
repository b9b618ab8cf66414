"""A seeded field of random irregular obstacles, the paper's external-flow setting."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from shapely.geometry import Point, Polygon

from ..scales import D0

Bounds = tuple[float, float, float, float]


def irregular(rng: np.random.Generator, centre: Sequence[float], radius: float, vertices: int = 24) -> Polygon:
    """A star-shaped blob: a circle whose radius wobbles with a few low harmonics of random phase."""
    theta = np.linspace(0.0, 2 * np.pi, vertices, endpoint=False)
    wobble = np.ones_like(theta)
    for k in (2, 3, 4):
        wobble += rng.uniform(0.0, 0.3 / k) * np.cos(k * theta + rng.uniform(0.0, 2 * np.pi))
    r = radius * wobble
    return Polygon(np.column_stack([centre[0] + r * np.cos(theta), centre[1] + r * np.sin(theta)]))


def random_obstacles(
    seed: int | np.random.Generator,
    domain: Bounds,
    count: int,
    radius: tuple[float, float] = (1.0 * D0, 2.5 * D0),
    min_gap: float = 0.0,
    keep_clear: Sequence[Sequence[float]] = (),
    clearance: float = 2 * D0,
    attempts: int = 2000,
) -> list[Polygon]:
    """Up to `count` irregular obstacles inside `domain`, at least `min_gap` apart and `clearance`
    away from every point of `keep_clear` (start, target). Fewer come back when the field is full."""
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    xmin, ymin, xmax, ymax = domain
    clear = [Point(p) for p in keep_clear]
    placed: list[Polygon] = []
    for _ in range(attempts):
        if len(placed) == count:
            break
        r = rng.uniform(*radius)
        # Room for the largest wobble (1 + 0.15 + 0.1 + 0.075 < 1.35).
        reach = 1.35 * r
        if xmax - xmin <= 2 * reach or ymax - ymin <= 2 * reach:
            continue
        centre = (rng.uniform(xmin + reach, xmax - reach), rng.uniform(ymin + reach, ymax - reach))
        blob = irregular(rng, centre, r)
        if any(blob.distance(p) < clearance for p in clear):
            continue
        if any(blob.distance(o) < min_gap or blob.intersects(o) for o in placed):
            continue
        placed.append(blob)
    return placed
