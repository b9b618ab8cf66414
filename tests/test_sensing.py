import numpy as np
import pytest
import shapely

from jellymission.geometry import World, circle, wall
from jellymission.geometry.occlusion import hidden
from jellymission.geometry.sensing import SeenMap, SensingConfig, Sensor

DOMAIN = (0.0, 0.0, 1.6, 1.6)
EYE = np.array([0.5, 0.8])


def seen_of(world, eye=EYE, config=SensingConfig()):
    sensor = Sensor(world, config)
    seen = SeenMap(sensor)
    seen.add(sensor.look(eye))
    return sensor, seen


def test_point_behind_a_wall_is_hidden():
    target = circle((0.75, 0.8), 0.03)
    world = World(domain=DOMAIN, obstacles=[target], walls=[wall((0.62, 0.6), (0.62, 1.0))])
    sensor, seen = seen_of(world)
    on_target = sensor.markers.line == 0
    assert not seen.seen[on_target].any()
    # The wall itself is seen, and only its face: a wall marker is never hidden by the wall's own edges.
    assert seen.seen[sensor.markers.line == 1].all()


def test_point_seen_through_a_gap():
    target = circle((0.75, 0.8), 0.03)
    gap = [wall((0.62, 0.6), (0.62, 0.77)), wall((0.62, 0.83), (0.62, 1.0))]
    world = World(domain=DOMAIN, obstacles=[target], walls=gap)
    sensor, seen = seen_of(world)
    on_target = sensor.markers.line == 0
    facing = on_target & (sensor.markers.points[:, 0] < 0.75)
    assert seen.seen[on_target].any()
    # Through a 0.06 slot at 0.12 from the eye only the part of the front face inside the slot's cone shows.
    slope = np.abs(sensor.markers.points[:, 1] - EYE[1]) / (sensor.markers.points[:, 0] - EYE[0])
    assert not seen.seen[on_target & (slope > 0.03 / 0.12 + 1e-9)].any()
    assert seen.seen[facing & (slope < 0.1)].all()


def test_far_side_of_a_circle_is_hidden_by_its_near_side():
    # Seen from distance d, a circle of radius r shows the arc of half-angle arccos(r / d).
    r, d = 0.1, 0.3
    fine = shapely.Point(EYE[0] + d, EYE[1]).buffer(r, quad_segs=256)  # polygon edges widen the arc
    world = World(domain=DOMAIN, obstacles=[fine])
    _, seen = seen_of(world, config=SensingConfig(marker_spacing=0.001))
    assert seen.coverage == pytest.approx(np.arccos(r / d) / np.pi, abs=0.01)


def test_range_limits_sight():
    world = World(domain=DOMAIN, obstacles=[circle((1.2, 0.8), 0.05)])
    _, far = seen_of(world)  # 0.65 away, beyond R = 0.4
    assert far.coverage == 0.0
    _, near = seen_of(world, config=SensingConfig(radius=0.8))
    assert near.coverage > 0.3


def test_with_short_sight_the_body_still_feels_a_wall_it_touches():
    """Sight of 0.5 d0 stops short of a wall the bell touches (its centre some 0.6 d0 away): the wall
    within `touch` is felt and mapped, its free water is not (probes go by sight alone)."""
    world = World(domain=DOMAIN, walls=[wall((0.56, 0.6), (0.56, 1.0))])
    probe = np.array([[0.53, 0.8]])  # 0.03 from the eye, inside the 0.05 sight
    near = np.array([[0.545, 0.8]])  # 0.045 from the eye
    blind = Sensor(world, SensingConfig(radius=0.05, touch=0.0))
    assert len(blind.look(EYE).markers) == 0
    body = Sensor(world, SensingConfig(radius=0.05))
    felt = body.look(EYE, np.vstack([probe, near, [[0.555, 0.8]]]))
    gap = np.abs(body.markers.points[felt.markers, 0] - EYE[0])
    assert len(felt.markers) > 0 and np.all(np.hypot(gap, body.markers.points[felt.markers, 1] - EYE[1]) <= 0.075)
    assert felt.probes.tolist() == [True, True, False]


def test_running_map_accumulates_and_completes():
    world = World(domain=DOMAIN, obstacles=[circle((0.8, 0.8), 0.1)])
    sensor = Sensor(world)
    seen = SeenMap(sensor)
    coverage = []
    for angle in np.linspace(0, 2 * np.pi, 9)[:-1]:
        fresh = seen.add(sensor.look(np.array([0.8, 0.8]) + 0.3 * np.array([np.cos(angle), np.sin(angle)])))
        assert not np.isin(fresh, np.flatnonzero(~seen.seen)).any()
        coverage.append(seen.coverage)
    assert np.all(np.diff(coverage) >= 0) and seen.complete and coverage[-1] == pytest.approx(1.0)


def test_hidden_kernel_on_a_crossing():
    segments = np.array([[[1.0, -1.0], [1.0, 1.0]]])
    targets = np.array([[2.0, 0.0], [0.5, 0.0], [2.0, 3.0]])
    assert hidden(np.zeros(2), targets, segments).tolist() == [True, False, False]
    # A target on the segment itself is not hidden by it.
    assert hidden(np.zeros(2), np.array([[1.0, 0.0]]), segments).tolist() == [False]


def test_the_nearest_seen_point_is_on_the_seen_boundary_only():
    """Beside a seen wall the nearest seen marker is the foot of the perpendicular to within half a
    marker spacing; the hidden far side of a circle is not offered, and where nothing is near, NaN."""
    world = World(domain=DOMAIN, walls=[wall((0.7, 0.2), (0.7, 1.4))], obstacles=[circle((1.2, 0.8), 0.1)])
    sensor, seen = seen_of(world)
    nearest = seen.nearest_within(EYE, 0.6)
    probes = np.array([[0.6, 0.5], [0.65, 1.0]])
    assert np.allclose(nearest(probes), [[0.7, 0.5], [0.7, 1.0]], atol=sensor.config.marker_spacing / 2)
    # behind the wall (hidden from the eye) nothing of the circle is seen, and it is beyond 0.6 anyway
    assert np.all(nearest(np.array([[1.35, 0.8]]))[:, 0] == pytest.approx(0.7, abs=1e-12))
    assert np.isnan(seen.nearest_within(np.array([0.1, 0.1]), 0.05)(probes)).all()


def test_the_sectors_hold_the_nearest_seen_marker_in_each_direction_and_mirror():
    """Between two seen walls 0.2 and 0.3 to either side, a bell facing along them finds the near wall in
    the sectors on its left and the far one on its right, at the distance to the line through the
    sector's nearer edge; looking the other way along the corridor swaps them, as a mirror image does."""
    world = World(domain=DOMAIN, walls=[wall((0.1, 1.0), (1.5, 1.0)), wall((0.1, 0.5), (1.5, 0.5))])
    _, seen = seen_of(world, EYE, SensingConfig(radius=0.8))
    near = seen.nearest_within(EYE, 0.8)
    east = near.sectors(EYE[None], np.array([0.0]), 4)[0]  # sectors 0-3: ahead-left, behind-left, ...
    # the nearest marker in a quarter-plane bounded by the perpendicular is the foot or one marker spacing
    # (0.005) along from it: at most 0.005^2 / (2 * 0.2) = 6e-5 farther
    assert east == pytest.approx([0.2, 0.2, 0.3, 0.3], abs=1e-4)
    west = near.sectors(EYE[None], np.array([np.pi]), 4)[0]
    assert west == pytest.approx(east[::-1], abs=1e-4)
    # in eight sectors the ones 45-90 degrees off the axis see the wall no nearer than 0.2 / sin 45
    eight = near.sectors(EYE[None], np.array([0.0]), 8)[0]
    assert eight[0] == pytest.approx(0.2 / np.sin(np.radians(45)), rel=0.02) and eight[1] == pytest.approx(0.2, abs=1e-4)
    assert np.isinf(seen.nearest_within(np.array([0.1, 0.1]), 0.05).sectors(EYE[None], np.zeros(1), 4)).all()
