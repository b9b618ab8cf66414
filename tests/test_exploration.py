from pathlib import Path

import numpy as np
import pytest
import shapely

from jellymission.geometry import World, random_cave
from jellymission.planning.trip import kinematic_trip

D0 = 0.1
CAVES = Path(__file__).resolve().parents[1] / "missions" / "caves"


def explore_and_check(world: World, start) -> None:
    result = kinematic_trip(world, start, max_periods=600)
    assert result.coverage == pytest.approx(1.0) and result.explored_at_T is not None
    assert not result.exhausted
    assert result.reached and np.hypot(*(result.track[-1] - np.asarray(start))) <= D0
    # The planner never steered the swimmer into a wall, and the track never touches one.
    assert result.crossings == 0
    boundary = shapely.MultiLineString(list(world.boundary_lines))
    assert not shapely.LineString(result.track).intersects(boundary)
    assert world.free.contains(shapely.LineString(result.track))


@pytest.mark.parametrize("name", ["fork", "loop"])
def test_shipped_cave_is_fully_explored_and_swimmer_returns(name):
    world = World.from_file(CAVES / f"{name}.geojson")
    explore_and_check(world, world.start)


def test_shipped_caves_have_their_features():
    fork = World.from_file(CAVES / "fork.geojson")
    loop = World.from_file(CAVES / "loop.geojson")
    assert len(fork.cave.interiors) == 0 and len(loop.cave.interiors) == 1  # the loop's pillar
    for world in (fork, loop):
        assert world.domain == (0.0, 0.0, 3.2, 3.2)


def random_world(seed: int) -> World:
    cave = random_cave(seed, loop=seed % 2 == 0)
    return World(domain=cave.domain, cave=cave.polygon, start=cave.start)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_cave_is_fully_explored(seed):
    world = random_world(seed)
    explore_and_check(world, world.start)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(20))
def test_twenty_random_caves_are_fully_explored(seed):
    world = random_world(seed)
    explore_and_check(world, world.start)


def test_kinematic_trip_is_reproducible():
    world = random_world(5)
    first = kinematic_trip(world, world.start, max_periods=20)
    again = kinematic_trip(world, world.start, max_periods=20)
    assert np.array_equal(first.track, again.track)
