"""Sensing: the boundary markers and free-space probes visible within range R, and the running map of them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from ..scales import D0
from .occlusion import hidden
from .world import World


class SensingConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    radius: float = Field(4 * D0, gt=0, description="sensing range R around the mass centre, domain units (4 d0)")
    # With short sight the wall must still be found somehow: the bell's centre is some 0.6 d0 from a wall
    # it touches, so a sight radius of 0.5 d0 alone would never see the wall it is pressed against.
    touch: float = Field(
        0.075, ge=0, description="boundary this close to the mass centre is felt by the body and mapped, "
        "whatever R (it matters only when R is shorter); domain units (0.75 d0)")
    marker_spacing: float = Field(
        D0 / 20, gt=0,
        description="spacing of the boundary points the swimmer can see, domain units; a tenth of a maze cell, so that "
        "a wall seldom crosses a cell without leaving a point in it (only across a corner tip)",
    )


@dataclass(frozen=True)
class Sighting:
    markers: np.ndarray  # indices of the boundary markers seen
    probes: np.ndarray  # bool per probe point: within range and in line of sight


class Sensor:
    """The swimmer's eye: sees a marker when it is within R and the sight line crosses no other boundary."""

    def __init__(self, world: World, config: SensingConfig = SensingConfig()):
        self.config = config
        self.markers = world.markers(config.marker_spacing)
        self.segments = self.markers.segments
        outline = self.markers.outline
        self._start, self._direction = outline[:, 0, :], outline[:, 1, :] - outline[:, 0, :]

    def look(self, eye: np.ndarray, probes: np.ndarray | None = None) -> Sighting:
        eye = np.asarray(eye, dtype=float)
        radius = self.config.radius
        reach = max(radius, self.config.touch)  # of boundary; free water is known by sight alone
        points = self.markers.points
        candidates = np.flatnonzero(np.sum((points - eye) ** 2, axis=1) <= reach * reach)
        # Occluders are the exact outline pieces (few) rather than the marker polyline (many); only
        # pieces that come within R of the eye can cut a sight line.
        relative = eye - self._start
        length2 = np.maximum(np.sum(self._direction**2, axis=1), 1e-300)
        t = np.clip(np.sum(relative * self._direction, axis=1) / length2, 0.0, 1.0)
        gap2 = np.sum((relative - t[:, None] * self._direction) ** 2, axis=1)
        chosen = np.flatnonzero(gap2 <= reach * reach)
        local = np.full(len(self.markers.outline) + 1, -1, dtype=np.int64)  # slot -1 keeps "none" as -1
        local[chosen] = np.arange(len(chosen))
        occluders = self.markers.outline[chosen]
        own = local[self.markers.own[candidates]]
        seen = candidates[~hidden(eye, points[candidates], occluders, own)]
        if probes is None:
            visible = np.zeros(0, dtype=bool)
        else:
            probes = np.asarray(probes, dtype=float)
            visible = np.sum((probes - eye) ** 2, axis=1) <= radius * radius
            inside = np.flatnonzero(visible)
            visible[inside] = ~hidden(eye, probes[inside], occluders)
        return Sighting(seen, visible)


class SeenMap:
    """Everything seen so far: a flag per boundary marker, and the coverage of the boundary length."""

    def __init__(self, sensor: Sensor):
        self.sensor = sensor
        self.seen = np.zeros(len(sensor.markers.points), dtype=bool)

    def add(self, sighting: Sighting) -> np.ndarray:
        """Record a sighting; returns the markers seen for the first time."""
        fresh = sighting.markers[~self.seen[sighting.markers]]
        self.seen[fresh] = True
        return fresh

    @property
    def points(self) -> np.ndarray:
        return self.sensor.markers.points[self.seen]

    @property
    def coverage(self) -> float:
        """Fraction of the total boundary length seen, 0..1 (1.0 for a world without boundaries)."""
        weights = self.sensor.markers.weights
        total = weights.sum()
        return float(weights[self.seen].sum() / total) if total > 0 else 1.0

    def walls_near(self, eye: np.ndarray, radius: float) -> np.ndarray:
        """(k, 2, 2) edges between two seen markers with an end within `radius` of eye."""
        markers = self.sensor.markers
        edges = markers.edges
        near = self.seen & (np.sum((markers.points - eye) ** 2, axis=1) <= radius * radius)
        chosen = self.seen[edges[:, 0]] & self.seen[edges[:, 1]] & (near[edges[:, 0]] | near[edges[:, 1]])
        return self.sensor.segments[chosen]

    def nearest_within(self, eye: np.ndarray, radius: float) -> NearMarkers:
        """The seen boundary markers within `radius` of eye, asked where the nearest of them is (NaN rows
        where none is). Markers are d0/20 apart: beyond 0.5 d0 from the boundary the nearest one's
        distance is the boundary's within 0.001 d0, and its bearing within 3 degrees."""
        markers = self.sensor.markers.points
        return NearMarkers(markers[self.seen & (np.sum((markers - eye) ** 2, axis=1) <= radius * radius)])

    @property
    def complete(self) -> bool:
        return bool(self.seen.all())



class NearMarkers:
    """Boundary markers near a bell, as a controller reads them: called with points (n, 2), the nearest
    marker to each (NaN rows where there are none); sectors() the nearest marker's distance in each of
    equal sectors round each point's heading."""

    def __init__(self, points: np.ndarray):
        self.points = np.asarray(points, dtype=float).reshape(-1, 2)

    def __call__(self, xy: np.ndarray) -> np.ndarray:
        xy = np.asarray(xy, dtype=float)
        if not len(self.points):
            return np.full(xy.shape, np.nan)
        return self.points[np.argmin(np.sum((xy[:, None, :] - self.points[None]) ** 2, axis=2), axis=1)]

    def sectors(self, xy: np.ndarray, psi: np.ndarray, count: int) -> np.ndarray:
        """(n, count) distance from each point to the nearest marker whose bearing from the heading psi lies in
        sector k = [k, k + 1) * 360 / count degrees, counted anticlockwise (inf where none does). Sector k of a
        mirror image is sector count - 1 - k of the original."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        out = np.full((len(xy), count), np.inf)
        if not len(self.points):
            return out
        d = self.points[None] - xy[:, None, :]
        distance = np.hypot(d[..., 0], d[..., 1])
        bearing = np.mod(np.arctan2(d[..., 1], d[..., 0]) - np.asarray(psi, dtype=float).reshape(-1, 1), 2 * np.pi)
        sector = np.minimum((bearing * (count / (2 * np.pi))).astype(int), count - 1)
        for k in range(count):
            out[:, k] = np.where(sector == k, distance, np.inf).min(axis=1)
        return out
