"""Worlds of Shapely geometry: shapes, files, validation, boundary markers, and what a swimmer sees of them (sensing, occlusion)."""

from .caves import RandomCave, random_cave
from .field import irregular, random_obstacles
from .io import Drawing, Shape, read_shapes
from .markers import Markers
from .passage import narrowest_width
from .shapes import as_polygon, box, circle, wall
from .world import MIN_PASSAGE, PAPER_DOMAIN, World

__all__ = [
    "Drawing", "MIN_PASSAGE", "PAPER_DOMAIN", "Markers", "RandomCave", "Shape", "World", "as_polygon", "box",
    "circle", "irregular", "narrowest_width", "random_cave", "random_obstacles", "read_shapes", "wall",
]
