"""Reading user geometry from GeoJSON or WKT files, with each shape's role (cave, obstacle, wall, start, target)."""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import shape as geojson_shape
from shapely.geometry.base import BaseGeometry

from ..errors import GeometryError

ROLES = ("cave", "obstacle", "wall", "start", "target")


@dataclass(frozen=True)
class Shape:
    geometry: BaseGeometry
    role: str | None  # None: the file did not say; the caller decides


@dataclass(frozen=True)
class Drawing:
    shapes: list[Shape]
    bbox: tuple[float, float, float, float] | None  # GeoJSON's top-level "bbox", taken as the domain


def read_shapes(path: str | Path) -> Drawing:
    """Every shape in a GeoJSON (FeatureCollection, Feature or bare geometry) or WKT file."""
    path = Path(path)
    source = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise GeometryError(source, f"cannot read the file ({exc.__class__.__name__}: {exc})") from None
    stripped = text.lstrip()
    if not stripped:
        raise GeometryError(source, "empty file; expected GeoJSON or WKT")
    if stripped[0] in "{[":
        return _from_geojson(text, source)
    try:
        geometry = shapely.from_wkt(stripped.strip())
    except shapely.errors.GEOSException:
        raise GeometryError(source, "neither GeoJSON nor WKT (WKT parse failed)") from None
    return Drawing([Shape(part, None) for part in _parts(geometry)], None)


def _from_geojson(text: str, source: str) -> Drawing:
    try:
        document = json.loads(text)
    except json.JSONDecodeError as exc:
        raise GeometryError(source, f"not valid GeoJSON: {exc.msg} at line {exc.lineno}") from None
    if not isinstance(document, dict) or "type" not in document:
        raise GeometryError(source, "not GeoJSON: the top level must be an object with a 'type'")
    if document["type"] == "FeatureCollection":
        features = document.get("features")
        if not isinstance(features, list):
            raise GeometryError(source, "FeatureCollection without a 'features' list")
    elif document["type"] == "Feature":
        features = [document]
    else:
        features = [{"type": "Feature", "geometry": document, "properties": {}}]
    shapes = []
    for number, feature in enumerate(features):
        where = f"feature {number}"
        if not isinstance(feature, dict) or feature.get("geometry") is None:
            raise GeometryError(source, f"{where} has no geometry")
        role = (feature.get("properties") or {}).get("role")
        if role is not None and role not in ROLES:
            raise GeometryError(source, f"{where} has role {role!r}; expected one of {', '.join(ROLES)}")
        try:
            with warnings.catch_warnings():  # NaN coordinates warn in shapely before the check below names them
                warnings.simplefilter("ignore", RuntimeWarning)
                geometry = geojson_shape(feature["geometry"])
        except (KeyError, TypeError, ValueError, AttributeError, IndexError,
                shapely.errors.GEOSException) as exc:
            raise GeometryError(source, f"{where}: malformed GeoJSON geometry ({exc})") from None
        if not np.all(np.isfinite(shapely.get_coordinates(geometry))):
            raise GeometryError(source, f"{where}: a coordinate is not a finite number (NaN or infinity)")
        shapes.extend(Shape(part, role) for part in _parts(geometry))
    bbox = document.get("bbox")
    if bbox is not None:
        if not (isinstance(bbox, list) and len(bbox) == 4 and all(isinstance(v, (int, float)) for v in bbox)):
            raise GeometryError(source, f"bbox must be [xmin, ymin, xmax, ymax], got {bbox!r}")
        bbox = tuple(float(v) for v in bbox)
    return Drawing(shapes, bbox)


def _parts(geometry: BaseGeometry) -> list[BaseGeometry]:
    if hasattr(geometry, "geoms"):
        return [leaf for part in geometry.geoms for leaf in _parts(part)]
    return [geometry]
