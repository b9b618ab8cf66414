"""Contact (solvers/contact.py): the walls' short-range repulsion on a body's markers, and nothing beyond it."""

import numpy as np
import pytest

from jellymission.bodies import FluidBody
from jellymission.swimmer import FlowParameters, Swimmer
from jellymission.swimmer.actions import Action
from solvers import Fluid, Grid, RigidBoundary, Simulation, SolverInputError
from solvers.contact import Contact


def test_the_push_is_along_the_line_from_the_nearest_wall_marker_and_fades_to_nothing_at_its_reach():
    walls = np.c_[np.linspace(0.0, 1.0, 201), np.zeros(201)]  # y = 0, markers 0.005 apart
    contact = Contact(walls, h=0.01, strength=2.0)  # reach 3 cells: 0.03
    points = np.array([[0.5, 0.01], [0.5, 0.02], [0.5, 0.05], [0.505, -0.015]])
    forces = np.array([[0.0, -4.0], [1.0, 0.0], [0.0, 0.0], [0.0, 0.0]])  # largest marker force: 4
    before = forces.copy()
    assert contact.add(points, forces) == 3
    push = forces - before
    assert push[0] == pytest.approx([0.0, 2.0 * 4.0 * (1 - 0.01 / 0.03) ** 2])
    assert push[1] == pytest.approx([0.0, 2.0 * 4.0 * (1 - 0.02 / 0.03) ** 2])
    assert np.all(push[2] == 0.0)  # beyond the reach: untouched
    assert push[3][1] < 0 and abs(push[3][0]) < 1e-12  # below the wall, pushed down
    with pytest.raises(SolverInputError, match="contact"):
        Contact(walls, 0.01, strength=0.0)
    with pytest.raises(SolverInputError, match="contact"):
        Simulation(Grid(32, 1.0), Fluid(1.0, 0.01), 1e-3, contact=-1.0)


def test_far_from_every_wall_contact_changes_no_bit_and_a_checkpoint_keeps_it(tmp_path):
    flows = [FlowParameters(resolution=8, contact=c) for c in (0.0, 1.0)]
    y = np.arange(0.0, 1.6, 0.005)
    runs = []
    for flow in flows:
        wall = RigidBoundary("wall", np.c_[np.full_like(y, 1.3), y])
        swimmer = Swimmer(centre=(0.6, 0.6), flow=flow, rigids=[wall])
        swimmer.decide(Action.FORWARD)
        runs.append(swimmer)
    assert np.array_equal(runs[0].sim.u, runs[1].sim.u)
    assert np.array_equal(runs[0].bell.points, runs[1].bell.points)
    assert runs[1].sim.contact_steps == 0  # what a run's summary reports: it changed nothing
    resumed = Simulation.load(runs[1].sim.save(tmp_path / "c.npz"))
    assert resumed.contact == 1.0 and runs[0].sim.contact == 0.0


def test_a_bell_two_cells_off_a_wall_is_pushed_and_the_count_is_checkpointed(tmp_path):
    flow = FlowParameters(resolution=8, contact=1.0)
    h = flow.grid().h
    probe = Swimmer(centre=(0.6, 0.6), flow=flow)
    y = np.arange(0.0, 1.6, 0.005)
    wall = RigidBoundary("wall", np.c_[np.full_like(y, probe.bell.points[:, 0].max() + 2 * h), y])
    swimmer = Swimmer(centre=(0.6, 0.6), flow=flow, rigids=[wall])
    swimmer.decide(Action.FORWARD)
    steps = FluidBody(swimmer).contact_steps  # what a mission's summary reports
    assert 0 < steps <= swimmer.sim.step_index
    assert Simulation.load(swimmer.sim.save(tmp_path / "c.npz")).contact_steps == steps


@pytest.mark.slow
def test_a_bell_swimming_at_a_wall_keeps_out_of_its_kernels():
    """A bell swims straight at a wall 1.5 d0 ahead for six periods, then turns for six (d0/8). Without
    contact its markers close to 1.8 cells of the wall's, inside the two kernels' overlap, and it turns
    24 degrees; with contact 1 the gap stays above 2.4 cells and it turns 31 (measured 2026-12-17)."""
    results = {}
    for c in (0.0, 1.0):
        flow = FlowParameters(resolution=8, contact=c)
        h = flow.grid().h
        x = np.arange(0.0, 1.6, 0.004)
        swimmer = Swimmer(centre=(0.8, 0.6), flow=flow, rigids=[RigidBoundary("wall", np.c_[x, np.full_like(x, 0.75)])])
        gaps = []
        for action in [Action.FORWARD] * 24 + [Action.RIGHT] * 24:
            swimmer.decide(action)
            gaps.append(np.min(np.abs(swimmer.bell.points[:, 1] - 0.75)) / h)
        apex, centre = swimmer.bell.points[len(swimmer.bell.points) // 2], swimmer.bell.points.mean(0)
        results[c] = (min(gaps[16:]), np.degrees(np.arctan2(*(apex - centre)[::-1])))
    assert results[0.0][0] < 2.0 < 2.2 < results[1.0][0]
    assert 90 - results[1.0][1] > 90 - results[0.0][1] + 3
