"""The Gymnasium environment on the real solver, on a coarse grid (d0/8) and a handful of decisions."""

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from shapely.geometry import LineString

from jellymission.errors import ConfigError
from jellymission.geometry import World
from jellymission.learning.env import SwimmerEnv, observation
from jellymission.swimmer.state import states
from jellymission.swimmer.swimmer import FlowParameters, Record

FLOW = FlowParameters(resolution=8, box=0.8, stepping="fast")


@pytest.mark.filterwarnings("ignore:.*Box observation space:UserWarning")
def test_passes_gymnasium_checker():
    check_env(SwimmerEnv(flow=FLOW, max_periods=0.5), skip_render_check=True)


@pytest.mark.parametrize("kind, size", [("force15", 15), ("baseline12", 12)])
def test_world_start_heading_target_through_reset(kind, size):
    env = SwimmerEnv(state=kind, sensor="pressure_skin", flow=FLOW, max_periods=0.5)
    world = World(domain=(0, 0, 0.8, 0.8), walls=[LineString([(0.55, 0.1), (0.55, 0.7)])])
    target = np.array([0.4, 0.6])
    obs, info = env.reset(seed=0, options={"world": world, "start": (0.4, 0.3), "heading": 90, "target": target})
    assert obs.shape == (size,) and env.observation_space.contains(obs)
    assert np.allclose(Record(**info["record"]).centre, (0.4, 0.3), atol=1e-12)
    rows = [info["row"]]
    ends = []
    for _ in range(2):
        obs, reward, terminated, truncated, info = env.step(0)
        rows.append(info["row"])
        ends.append((terminated, truncated, info["end"]))
    # the observation is the state module's, from the raw rows, and the skin feels the wall on the right
    assert np.allclose(obs, states(np.array(rows), target, kind, "pressure_skin")[-1].astype(np.float32))
    assert ends == [(False, False, None), (False, True, "period_limit")]
    assert len(env.swimmer.sim.rigids) == 1


def test_observation_at_rest_has_no_velocity():
    env = SwimmerEnv(flow=FLOW)
    obs, info = env.reset(seed=3)
    assert np.all(obs[6:8] == 0) and obs[10] == 0 and obs[-1] == 0  # u, Omega, quarter 0
    assert np.allclose(observation(np.array([info["row"]]), env.target, "force15", "pressure_skin"), obs)


def test_world_outside_the_box_is_refused():
    env = SwimmerEnv(flow=FLOW)
    with pytest.raises(ConfigError, match="world"):
        env.reset(seed=0, options={"world": World(domain=(0, 0, 3.2, 3.2))})
