"""tools/mpc_prices.py: it logs what mpc priced and changes nothing it swims."""

import importlib.util
from pathlib import Path

import numpy as np

from jellymission.controllers import load as load_controller

ROOT = Path(__file__).resolve().parents[1]


def _tool():
    spec = importlib.util.spec_from_file_location("mpc_prices", ROOT / "tools" / "mpc_prices.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_priced_controller_swims_as_mpc_and_logs_both_prices():
    """The same strokes as the controller it wraps; each line's berthed row is the cheapest plan per first
    stroke, the other row the same plans with no clearance, and with a wall close by the two differ."""
    tool = _tool()
    mpc = load_controller("mpc")
    priced = tool.PricedMPC(mpc)
    h = mpc.model.config.history
    rng = np.random.default_rng(7)
    b = 4
    motion = np.tile([0.0, 0.04, 0.0], (b, h, 1)) + rng.normal(0, [0.05, 0.005, 0.003], (b, h, 3))
    past = rng.integers(0, 4, (b, h))
    psi, centre = rng.uniform(-np.pi, np.pi, b), rng.uniform(0.5, 0.9, (b, 2))
    path = np.array([[0.6, 0.6], [1.0, 0.9], [1.1, 1.4]])
    pilot = np.repeat(path[1:2], b, axis=0)
    clearance = lambda xy: np.hypot(*(np.atleast_2d(xy) - [0.7, 0.7]).T)  # noqa: E731
    swum = priced.choose_many(motion, past, psi, centre, pilot, path, clearance)
    assert swum.tolist() == mpc.choose_many(motion, past, psi, centre, pilot, path, clearance).tolist()
    assert len(priced.lines) == b
    plans = np.vstack([np.full((1, 2), -1), mpc.plans])
    cost, first = mpc.rollout(motion, past, psi, centre, pilot, plans, path, clearance)
    for k, line in enumerate(priced.lines):
        assert line["cost"] == np.round([cost[k][first[k] == a].min() for a in range(4)], 3).tolist()
        assert line["swum"] == tool.STROKES[swum[k]]
    assert any(line["cost"] != line["cost_no_berth"] for line in priced.lines)
