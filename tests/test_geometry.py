import json

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Polygon

from jellymission.errors import GeometryError
from jellymission.geometry import (
    World,
    box,
    circle,
    random_cave,
    random_obstacles,
    wall,
)

CAVE = [(0.2, 0.2), (1.4, 0.2), (1.4, 1.4), (0.2, 1.4)]


def test_boundary_points_are_spaced_and_weighted():
    world = World(domain=(0, 0, 1.6, 1.6), obstacles=[circle((0.5, 0.5), 0.1), box(1.0, 1.0, 1.2, 1.3)],
                  walls=[wall((0.2, 1.5), (1.4, 1.5))])
    spacing = 0.003125 / 2
    markers = world.markers(spacing)
    assert world.boundary_points(spacing).dtype == np.float64
    assert markers.points.shape == (len(markers.weights), 2)
    gaps = np.hypot(*(markers.points[markers.edges[:, 1]] - markers.points[markers.edges[:, 0]]).T)
    assert gaps.max() <= spacing * (1 + 1e-9)
    assert markers.weights.sum() == pytest.approx(world.boundary_length, rel=1e-12)
    # Every marker lies on the geometry it samples.
    lines = shapely.MultiLineString(list(world.boundary_lines))
    assert shapely.distance(shapely.points(markers.points), lines).max() < 1e-9
    # Open wall: both ends present; closed rings: no duplicate seam point.
    assert len(np.unique(markers.points.round(12), axis=0)) == len(markers.points)


def test_cave_from_points_polygon_and_wkt_agree(tmp_path):
    path = tmp_path / "cave.wkt"
    path.write_text(Polygon(CAVE).wkt)
    from_points = World(domain=(0, 0, 1.6, 1.6), cave=CAVE)
    from_polygon = World(domain=(0, 0, 1.6, 1.6), cave=Polygon(CAVE))
    from_wkt = World.from_file(path, domain=(0, 0, 1.6, 1.6))
    assert from_points.cave.equals(from_polygon.cave) and from_wkt.cave.equals(from_points.cave)


def test_geojson_roles_and_bbox(tmp_path):
    path = tmp_path / "world.geojson"
    path.write_text(json.dumps({
        "type": "FeatureCollection", "bbox": [0, 0, 1.6, 1.6],
        "features": [
            {"type": "Feature", "properties": {"role": "cave"}, "geometry": shapely.geometry.mapping(Polygon(CAVE))},
            {"type": "Feature", "properties": {"role": "obstacle"},
             "geometry": shapely.geometry.mapping(circle((0.8, 0.8), 0.1))},
            {"type": "Feature", "properties": {"role": "start"}, "geometry": {"type": "Point", "coordinates": [0.4, 0.4]}},
        ],
    }))
    world = World.from_file(path)
    assert world.domain == (0, 0, 1.6, 1.6)
    assert len(world.obstacles) == 1 and np.allclose(world.start, (0.4, 0.4))
    assert not world.free.contains(shapely.Point(0.8, 0.8))


def _one_line_error(call, *fragments):
    with pytest.raises(GeometryError) as caught:
        call()
    message = str(caught.value)
    assert "\n" not in message
    for fragment in fragments:
        assert fragment in message, message
    return message


def test_open_polyline_as_cave(tmp_path):
    path = tmp_path / "open.geojson"
    path.write_text(json.dumps(shapely.geometry.mapping(LineString(CAVE))))
    _one_line_error(lambda: World.from_file(path), "open.geojson", "open LineString")


def test_self_intersecting_polygon(tmp_path):
    path = tmp_path / "bowtie.wkt"
    path.write_text("POLYGON ((0.2 0.2, 1.4 1.4, 1.4 0.2, 0.2 1.4, 0.2 0.2))")
    _one_line_error(lambda: World.from_file(path, domain=(0, 0, 1.6, 1.6)), "bowtie.wkt", "Self-intersection")


@pytest.mark.parametrize("text, problem", [
    ("this is neither", "neither GeoJSON nor WKT"),
    ('{"type": "FeatureCollection", "features": [', "not valid GeoJSON"),
    ('{"type": "Feature", "geometry": {"type": "Polygon", "coordinates": 7}}', "malformed GeoJSON"),
    ("", "empty file"),
])
def test_not_geojson_or_wkt(tmp_path, text, problem):
    path = tmp_path / "junk.txt"
    path.write_text(text)
    _one_line_error(lambda: World.from_file(path), "junk.txt", problem)


def test_start_inside_obstacle(tmp_path):
    path = tmp_path / "cave.wkt"
    path.write_text(Polygon(CAVE, holes=[list(box(0.6, 0.6, 1.0, 1.0).exterior.coords)]).wkt)
    obstacle = circle((0.5, 1.1), 0.1)
    _one_line_error(lambda: World.from_file(path, domain=(0, 0, 1.6, 1.6), start=(0.8, 0.8)),
                    "cave.wkt", "start (0.8, 0.8) is inside a pillar")
    _one_line_error(lambda: World(domain=(0, 0, 1.6, 1.6), cave=CAVE, obstacles=[obstacle], start=(0.5, 1.1),
                                  source="mission.yaml"), "mission.yaml", "start (0.5, 1.1) is inside obstacle 0")
    _one_line_error(lambda: World(domain=(0, 0, 1.6, 1.6), cave=CAVE, start=(1.5, 1.5)), "outside the cave")


def test_narrow_passage_names_width():
    # Two rooms joined by a 0.1-wide slot: usable by nothing wider than one bell.
    rooms = shapely.union_all([box(0.1, 0.1, 0.7, 0.7), box(0.9, 0.1, 1.5, 0.7), box(0.6, 0.35, 1.0, 0.45)])
    message = _one_line_error(lambda: World(domain=(0, 0, 1.6, 1.6), cave=rooms), "narrowest width 0.1")
    assert "0.2" in message
    World(domain=(0, 0, 1.6, 1.6), cave=rooms, min_passage=0.09)


def test_geometry_must_stay_in_domain():
    _one_line_error(lambda: World(domain=(0, 0, 1, 1), obstacles=[circle((0.95, 0.5), 0.1)]),
                    "obstacle 0", "leaves the domain")


def test_random_fields_and_caves_are_seeded():
    first = random_obstacles(7, (0, 0, 3.2, 3.2), 12, min_gap=0.05, keep_clear=[(0.3, 0.3)])
    again = random_obstacles(7, (0, 0, 3.2, 3.2), 12, min_gap=0.05, keep_clear=[(0.3, 0.3)])
    assert len(first) == 12 and all(a.equals(b) for a, b in zip(first, again))
    assert all(a.distance(b) >= 0.05 for i, a in enumerate(first) for b in first[i + 1:])
    assert all(o.distance(shapely.Point(0.3, 0.3)) >= 0.2 for o in first)
    assert random_cave(3).polygon.equals(random_cave(3).polygon)
    assert not random_cave(3).polygon.equals(random_cave(4).polygon)


def test_each_marker_lies_on_its_own_outline_pieces():
    world = World(domain=(0, 0, 1.6, 1.6), cave=CAVE, obstacles=[circle((0.8, 0.8), 0.1)])
    markers = world.markers(0.01)
    first = markers.outline[markers.own[:, 0]]
    assert _distance_to_pieces(markers.points, first).max() < 1e-12
    second = markers.own[:, 1] >= 0
    assert second.sum() >= 4  # the cave's corners are markers on two pieces
    assert _distance_to_pieces(markers.points[second], markers.outline[markers.own[second, 1]]).max() < 1e-12


def _distance_to_pieces(points, pieces):
    start, direction = pieces[:, 0], pieces[:, 1] - pieces[:, 0]
    t = np.clip(np.sum((points - start) * direction, axis=1) / np.sum(direction**2, axis=1), 0, 1)
    return np.hypot(*(points - start - t[:, None] * direction).T)
