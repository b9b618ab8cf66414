"""Rectangular periodic boxes (nx != ny, square cells) and boxes sized to the world (solver.box: auto)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ellipse_ring, ring_body
from mission_helpers import tiny

from solvers import (
    Fluid,
    Fringe,
    Grid,
    RigidBoundary,
    Simulation,
    SolverInputError,
    divergence,
    kinetic_energy,
)
from solvers.grid import fft_friendly, next_fft_friendly

MISSIONS = Path(__file__).resolve().parents[1] / "missions"
NU = 0.01


def run_tgv_box(nx: int, ny: int, kx: float, ky: float, h: float, t_end: float = 1.0) -> tuple[float, float]:
    """The decaying single-mode vortex with different wavenumbers per axis (psi = sin(kx x) sin(ky y)
    is an eigenfunction of the Laplacian, so the nonlinear term is a pure gradient): an axis mix-up
    in the FFT symbols or the stencils decays or moves it wrongly."""
    grid = Grid.box(nx, ny, h)
    h = grid.h
    steps = int(np.ceil(t_end / (0.2 * h)))
    sim = Simulation(grid, Fluid(1.0, NU), t_end / steps)
    xf, xc, yf, yc = grid.faces(0), grid.centres(0), grid.faces(1), grid.centres(1)
    u0 = np.sin(kx * xf)[:, None] * np.cos(ky * yc)[None, :]
    v0 = -(kx / ky) * np.cos(kx * xc)[:, None] * np.sin(ky * yf)[None, :]
    sim.set_velocity(u0, v0, project=False)
    e0 = kinetic_energy(sim.u, sim.v, h)
    sim.run(steps)
    decay = np.exp(-NU * (kx**2 + ky**2) * sim.time)
    err = max(np.abs(sim.u - u0 * decay).max(), np.abs(sim.v - v0 * decay).max())
    return err, kinetic_energy(sim.u, sim.v, h) / (e0 * decay**2)


def test_fft_friendly_counts():
    assert [n for n in range(8, 40) if fft_friendly(n)] == [8, 9, 10, 12, 14, 15, 16, 18, 20, 21, 24, 25, 27, 28,
                                                           30, 32, 35, 36]
    assert next_fft_friendly(363) == 375 and next_fft_friendly(465) == 480 and next_fft_friendly(512) == 512
    with pytest.raises(SolverInputError, match="grid.ny"):
        Grid(64, 1.0, 88)
    g = Grid(64, 1.0, 96)
    assert g.shape == (64, 96) and g.ly == 1.5 and g.lengths == (1.0, 1.5) and not g.square
    assert Grid(64, 1.0) == Grid(64, 1.0, 64) and Grid(64, 1.0).ly == 1.0


def test_taylor_green_on_64x128_converges_at_the_square_order():
    # the 2 pi x 4 pi box with the mode (1, 1/2) on 32x64 and 64x128, against the 4 pi square holding
    # two periods of the same mode at the same h: the rectangle is that square's periodic half, so
    # both must give one error and one order
    rect = [run_tgv_box(n, 2 * n, 1.0, 0.5, 2 * np.pi / n)[0] for n in (32, 64)]
    square = [run_tgv_box(2 * n, 2 * n, 1.0, 0.5, 2 * np.pi / n)[0] for n in (32, 64)]
    order_rect, order_square = np.log2(rect[0] / rect[1]), np.log2(square[0] / square[1])
    print(f"TGV errors 32x64, 64x128: {rect} (order {order_rect:.3f}); squares {square} (order {order_square:.3f})")
    assert order_rect >= 1.8
    assert abs(order_rect - order_square) < 0.01
    assert np.allclose(rect, square, rtol=1e-6, atol=0)
    _, ratio = run_tgv_box(64, 128, 1.0, 0.5, 2 * np.pi / 64)
    assert abs(ratio - 1.0) < 0.005  # energy follows the exact decay, as on the 64^2 square


def test_taylor_green_rectangle_along_y_is_the_transpose():
    # the same vortex turned by 90 degrees in a 128x64 box: the y-axis operators mirror the x-axis ones
    err_a, _ = run_tgv_box(64, 128, 1.0, 0.5, 2 * np.pi / 64)
    grid = Grid.box(128, 64, 4 * np.pi / 128)
    h = grid.h
    steps = int(np.ceil(1.0 / (0.2 * h)))
    sim = Simulation(grid, Fluid(1.0, NU), 1.0 / steps)
    xf, xc, yf, yc = grid.faces(0), grid.centres(0), grid.faces(1), grid.centres(1)
    u0 = -2.0 * np.sin(0.5 * xf)[:, None] * np.cos(yc)[None, :]
    v0 = np.cos(0.5 * xc)[:, None] * np.sin(yf)[None, :]
    sim.set_velocity(u0, v0, project=False)
    sim.run(steps)
    decay = np.exp(-NU * 1.25 * sim.time)
    err_b = max(np.abs(sim.u - u0 * decay).max(), np.abs(sim.v - v0 * decay).max())
    assert err_b == pytest.approx(err_a, rel=1e-6)


def rect_scene(coupling: str = "explicit", nx: int = 64, ny: int = 96) -> Simulation:
    """The conftest scene (ring, rigid circle, wall, fringe) in a 1 x 1.5 box (64 x 96, not a power of two)."""
    grid = Grid(nx, 1.0, ny)
    h, ly = grid.h, grid.ly
    ring = ring_body(ellipse_ring(0.12, 0.08, (0.5, 0.9), h / 2), 50.0, 0.9, 1e-4)
    th = np.linspace(0, 2 * np.pi, int(np.pi * 0.1 / (h / 2)) + 1, endpoint=False)
    circle = RigidBoundary("circle", np.c_[0.2 + 0.05 * np.cos(th), 1.2 + 0.05 * np.sin(th)])
    wy = np.arange(0.0, ly, h / 2)
    wall = RigidBoundary("wall", np.c_[np.full_like(wy, 0.8), wy])
    fringe = Fringe(0.85, 1.0, (0.1, 0.0), rate=20.0)
    return Simulation(grid, Fluid(1.0, 0.01), 2e-3, [ring], [circle, wall], fringe, coupling=coupling)


def test_divergence_at_round_off_on_a_rectangle():
    sim = rect_scene()
    sim.run(30)
    assert sim.u.shape == (64, 96)
    assert np.abs(sim.u).max() > 1e-3  # the ring and the fringe really drive the fluid
    div = divergence(sim.u, sim.v, sim.grid.h)
    assert np.abs(div).max() < 1e-10 * np.abs(sim.u).max() / sim.grid.h


@pytest.mark.parametrize("coupling", ["explicit", "implicit", "predicted"])
def test_checkpoint_resumes_bit_for_bit_on_a_rectangle(coupling, tmp_path):
    reference = rect_scene(coupling)
    reference.run(20)
    path = reference.save(tmp_path / "state.npz")
    reference.run(20)
    resumed = Simulation.load(path)
    assert resumed.grid == reference.grid and resumed.grid.shape == (64, 96)
    resumed.run(20)
    assert np.array_equal(resumed.u, reference.u) and np.array_equal(resumed.v, reference.v)
    for a, b in zip(reference.structures, resumed.structures):
        assert np.array_equal(a.points, b.points) and np.array_equal(a.forces, b.forces), a.name
    assert np.array_equal(resumed.pressure(), reference.pressure())


def test_swimmer_resumes_bit_for_bit_in_a_rectangle(tmp_path):
    from jellymission.swimmer.actions import Action
    from jellymission.swimmer.swimmer import FlowParameters, Swimmer

    flow = FlowParameters(box=(0.8, 0.4), resolution=8, stepping="fast")
    swimmer = Swimmer((0.4, 0.2), 0.0, flow)
    swimmer.decide(Action.FORWARD)
    swimmer.save(tmp_path / "bell.npz")
    swimmer.decide(Action.RIGHT)
    resumed = Swimmer.load(tmp_path / "bell.npz")
    assert resumed.flow.box == (0.8, 0.4) and resumed.sim.grid.shape == (64, 32)
    resumed.decide(Action.RIGHT)
    assert np.array_equal(resumed.bell.points, swimmer.bell.points)
    assert np.array_equal(resumed.sim.u, swimmer.sim.u)


def test_marker_leaving_a_rectangle_names_both_sides():
    grid = Grid(64, 1.0, 32)
    with pytest.raises(SolverInputError, match=r"\[0, 1\) x \[0, 0.5\)"):
        grid.check_inside(np.array([[0.5, 0.6]]), "rigid 'w'")


# --- solver.box -----------------------------------------------------------------------------------

def _scene(document: dict, base_dir: Path = MISSIONS):
    from jellymission.mission import Mission

    return Mission.from_dict(document, base_dir=base_dir).scene


def _cave(**solver) -> dict:
    from jellymission.mission import Mission

    document = Mission.from_yaml(MISSIONS / "cave_exploration.yaml").spec.model_dump(mode="json")
    document["solver"].update(solver)
    return document


def test_closed_cave_gets_a_tight_rectangular_box():
    scene = _scene(_cave())
    grid = scene.flow.grid()
    assert scene.flow.box == (2.34375, 3.0) and grid.shape == (375, 480)
    assert grid.nx * grid.ny < 0.7 * 512**2
    assert scene.box_rule.startswith("auto: the closed cave")
    # the box holds every marker with at least the kernels' reach to spare, and sits on the lattice of
    # the domain's own box, so the bell and the walls fall where they fall in cells in the 3.2 box
    h = grid.h
    assert scene.markers.min() >= 3 * h and np.all(scene.markers.max(axis=0) <= np.array(grid.lengths) - 3 * h)
    shift = (scene.origin - np.array(scene.world.domain[:2])) / h
    assert np.allclose(shift, np.round(shift), atol=1e-9)
    # sensing, maze and planner keep the world's domain
    assert scene.world.domain == (0.0, 0.0, 3.2, 3.2)


def test_resolved_mission_reruns_in_the_same_box():
    from jellymission.mission import Mission

    mission = Mission.from_dict(_cave(), base_dir=MISSIONS)
    resolved = yaml.safe_load(mission.resolved())
    assert resolved["solver"]["box"] == [2.34375, 3.0]
    again = Mission.from_dict(resolved, base_dir=MISSIONS).scene
    assert again.flow == mission.scene.flow and np.array_equal(again.origin, mission.scene.origin)
    assert np.array_equal(again.markers, mission.scene.markers)


def test_cave_in_the_old_square_box_is_unchanged():
    scene = _scene(_cave(box=3.2))
    assert scene.flow.box == 3.2 and scene.flow.grid().shape == (512, 512) and np.array_equal(scene.origin, [0, 0])


def test_open_world_keeps_its_domain():
    scene = _scene(tiny(solver__box="auto"))  # obstacles in open water, no domain: the 1.6 default box
    assert scene.flow.box == 1.6 and scene.flow.grid().shape == (128, 128)
    assert scene.box_rule.startswith("auto: the smallest power-of-two square")
    scene = _scene(tiny(solver__box="auto", world={"domain": [0, 0, 0.7, 0.4],
                                                  "obstacles": [{"circle": {"centre": [0.4, 0.2], "radius": 0.03}}]},
                        swimmer__start=[0.2, 0.2], target=[0.6, 0.3]))
    assert scene.flow.box == 0.8 and np.array_equal(scene.origin, [0, 0])


def test_rectangular_box_given_as_a_pair():
    scene = _scene(tiny(solver__box=[0.8, 1.2], target=[0.45, 1.0]))
    assert scene.flow.box == (0.8, 1.2) and scene.flow.grid().shape == (64, 96)
    assert scene.flow.lengths == (0.8, 1.2)
    square = _scene(tiny(solver__box=[0.8, 0.8]))
    assert square.flow.box == 0.8  # a square pair is the square, float and all


@pytest.mark.parametrize("box, why", [
    ("big", "must be auto"), (-0.8, "must be auto"), ([1.0], "must be auto"), ([0.8, 0.0], "must be auto"),
    (1.1, "2^a 3^b 5^c 7^d"),  # 88 cells at d0/8
    ([0.8, 0.85], "2^a 3^b 5^c 7^d"),  # 68 = 4 x 17 cells
    (0.8001, "2^a 3^b 5^c 7^d"),  # not a whole number of cells
])
def test_bad_box_is_one_line_naming_solver_box(box, why):
    from jellymission.mission import MissionError

    with pytest.raises(MissionError) as info:
        _scene(tiny(solver__box=box))
    message = str(info.value)
    assert "\n" not in message and message.startswith("solver.box: ") and why in message, message


def test_box_too_small_for_the_cave_is_one_line():
    from jellymission.mission import MissionError

    with pytest.raises(MissionError) as info:
        _scene(_cave(box=[2.0, 3.0]))
    message = str(info.value)
    assert "\n" not in message and message.startswith("solver.box: ") and "closed cave" in message, message


def test_flow_parameters_box_forms():
    from jellymission.episode import Watch, bell_in
    from jellymission.geometry import World
    from jellymission.swimmer.swimmer import FlowParameters

    square = FlowParameters(box=1.6)
    assert square.lengths == (1.6, 1.6) and square.grid() == Grid(256, 1.6)
    rect = FlowParameters(box=[1.6, 0.8])
    assert rect.box == (1.6, 0.8) and rect.lengths == (1.6, 0.8) and rect.grid().shape == (256, 128)
    assert FlowParameters(box=(1.6, 1.6)).box == 1.6
    with pytest.raises(SolverInputError, match="box"):
        FlowParameters(box=(1.6, -1.0))
    with pytest.raises(Exception, match="does not fit"):
        bell_in(World(domain=(0.0, 0.0, 1.6, 1.6)), np.array([0.8, 0.4]), 0.0, rect)
    watch = Watch(np.zeros((0, 2)), rect)
    for shape, end in (([[1.0, 0.4]], None), ([[0.4, 0.75]], "box"), ([[1.55, 0.4]], "box")):
        shape = np.array(shape)
        assert watch.end(shape, watch.gap(shape)) == end


@pytest.mark.slow
def test_cylinder_in_a_16_by_8_box():
    import cylinder  # tests/cylinder.py

    r = cylinder.run_cylinder(n=512, box=16.0, t_end=120.0, box_y=8.0)
    print(r)
    assert r["n"] == [512, 256]
    # the bands of the 16 D square (test_cylinder.py); 12.5% blockage raises both a little more
    assert 0.155 <= r["strouhal"] <= 0.185
    assert 1.25 <= r["mean_drag_coefficient"] <= 1.65
    assert r["shedding_periods_averaged"] >= 5
    assert r["max_boundary_slip_over_U"] < 0.01


@pytest.mark.slow
def test_bell_swims_the_same_in_a_1_6_by_0_8_box():
    """Measured (d0/16, fast, 4 T along the long axis): A0 0.289507 d0/T in 1.6 x 0.8 against 0.291344 in
    the 1.6 square (-0.63%), A1 -30.623 against -30.707 degrees (-0.27%). The 1.6 x 0.8 box is exactly the
    square with a second bell 0.8 above the first (same speed to 2e-12), so the 0.63% is the bell's
    periodic neighbours at 8 d0 instead of 16 d0 beside it, not the rectangle: the speed is held to 1%."""
    from jellymission.scales import QUARTER
    from jellymission.swimmer.actions import FORCES, Action
    from jellymission.swimmer.bell import Bell
    from jellymission.swimmer.swimmer import RHO, FlowParameters, Swimmer
    from solvers import Fluid, Simulation

    def swim(box, action: Action, periods: int = 4) -> tuple[float, float]:
        flow = FlowParameters(box=box, resolution=16, stepping="fast")
        lx, ly = flow.lengths
        # along the long axis, at the same place in cells in both boxes
        swimmer = Swimmer(centre=(0.35 * lx, ly / 2), heading=0.0, flow=flow)
        start, headings = swimmer.bell.centre(), [swimmer.bell.heading()]
        for _ in range(4 * periods):
            swimmer.decide(action)
            headings.append(swimmer.bell.heading())
        speed = float(np.linalg.norm(swimmer.bell.centre() - start) / 0.1 / periods)
        return speed, float(np.degrees(np.unwrap(headings)[-1] - headings[0]))

    def two_bells(periods: int = 4) -> float:
        """A0 in the 1.6 square with the rectangle's periodic image as a second bell."""
        flow = FlowParameters(box=1.6, resolution=16, stepping="fast")
        grid = flow.grid()
        bells = [Bell(grid.h, (0.56, y), 0.0, name=f"bell{k}") for k, y in enumerate((0.4, 1.2))]
        for b in bells:
            b.set_forces(*FORCES[Action.FORWARD])
        sim = Simulation(grid, Fluid(RHO, flow.mu), flow.step, [b.body for b in bells], coupling=flow.coupling_scheme)
        start = bells[0].centre()
        sim.run(int(round(4 * periods * QUARTER / flow.step)))
        return float(np.linalg.norm(bells[0].centre() - start) / 0.1 / periods)

    results = {(box if np.isscalar(box) else tuple(box), a.name): swim(box, a)
               for box in (1.6, (1.6, 0.8)) for a in (Action.FORWARD, Action.RIGHT)}
    image = two_bells()
    print(results, "two bells in the square:", image)
    speed_sq, speed_rect = results[(1.6, "FORWARD")][0], results[((1.6, 0.8), "FORWARD")][0]
    turn_sq, turn_rect = results[(1.6, "RIGHT")][1], results[((1.6, 0.8), "RIGHT")][1]
    assert speed_rect == pytest.approx(image, rel=1e-9)
    assert abs(turn_rect / turn_sq - 1) < 0.005
    assert abs(speed_rect / speed_sq - 1) < 0.01


@pytest.mark.slow
def test_cave_mission_swims_the_same_in_its_tight_box():
    """The fork cave mission's first 10 T in its tight box (375 x 480) against the 3.2 box (512^2): the same
    decisions, the track within 1% of the distance swum and the heading within 1 degree at every decision.
    The box keeps 0.5 d0 of water and 3 cells beyond the cave's walls (tools/box_margin.py at a1102b0: one period
    of A0 moved the centre by 2e-7 d0 and the skin force by 0.37%), so the only differences left are
    the far periodic images and the flow the walls leak; 1% and 1 degree are the issue's margins, some
    ten times what the margin study's one period leaves after ten."""
    from jellymission.mission import Mission
    from jellymission.swimmer.state import COL, axis_angle

    root = Path(__file__).parents[1] / "missions"
    document = yaml.safe_load((root / "cave_exploration.yaml").read_text())
    document["limits"] = {"periods": 10}
    document["output"] = {"record": False}
    tracks = {}
    for box in ("auto", 3.2):
        document["solver"]["box"] = box
        mission = Mission.from_dict(document, base_dir=root)
        summary, run = mission.swim()
        rows = np.array(run.episode.log.rows)
        tracks[box] = (mission.scene.flow.grid().shape, rows)
    (tight_shape, tight), (_, square) = tracks["auto"], tracks[3.2]
    assert tight_shape != (512, 512) and len(tight) == len(square) == 41
    assert np.array_equal(tight[:, COL["action"]], square[:, COL["action"]])
    xy = [COL["centre_x"], COL["centre_y"]]
    swum = np.sum(np.hypot(*np.diff(square[:, xy], axis=0).T))
    apart = np.hypot(*(tight[:, xy] - square[:, xy]).T).max()
    turn = np.degrees(np.abs(np.unwrap(axis_angle(tight)) - np.unwrap(axis_angle(square)))).max()
    print(f"swum {swum / 0.1:.3f} d0, apart at most {apart / swum:.2e} of it, heading {turn:.3g} degrees")
    assert apart < 0.01 * swum and turn < 1.0
