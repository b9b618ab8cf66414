"""A swimmer in the fluid: one bell in a Simulation, advanced one decision (a quarter period) at a time.

Each decision applies one action's muscle forces for T/4 and returns a raw record: the
three key points and the mass centre at its end, both force sensors averaged over the
quarter, the quarter index and the action. Everything the state, the reward and learning
need is a pure function of these records (state.py), so targets can be relabelled later.
"""

from __future__ import annotations

import io
import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from solvers import Fluid, RigidBoundary, Simulation, SolverInputError

from ..errors import ConfigError
from ..files import write_bytes
from ..scales import D0, PERIOD, QUARTER
from . import sensors as force_sensors
from .actions import FORCES, Action, regulate
from .bell import Bell, BellParameters
from .flow import RHO, FlowParameters


def _min_distance(a: np.ndarray, b: np.ndarray) -> float:
    from scipy.spatial import cKDTree

    return float(cKDTree(b).query(a)[0].min())


@dataclass
class Record:
    """One decision: what the swimmer did and what it felt, in world coordinates."""

    time: float
    quarter: int  # quarter of the period in which the decision was taken, 0..3
    action: int  # the action applied (after regulation)
    chosen: int  # the action asked for
    key_points: np.ndarray  # (3, 2): left tip, apex, right tip at the end of the quarter
    centre: np.ndarray  # (2,)
    lagrangian: np.ndarray  # (3,): Fx, Fy, M averaged over the quarter
    pressure_skin: np.ndarray  # (3,)

    def as_row(self) -> np.ndarray:
        return np.concatenate([[self.time, self.quarter, self.action, self.chosen], self.key_points.ravel(),
                               self.centre, self.lagrangian, self.pressure_skin])

    @classmethod
    def from_row(cls, row: np.ndarray) -> "Record":
        """The record that as_row() flattened (a checkpoint stores records as rows)."""
        row = np.asarray(row, dtype=float)
        return cls(float(row[0]), int(row[1]), int(row[2]), int(row[3]), row[4:10].reshape(3, 2).copy(),
                   row[10:12].copy(), row[12:15].copy(), row[15:18].copy())


ROW_FIELDS = ("time", "quarter", "action", "chosen", "left_x", "left_y", "apex_x", "apex_y", "right_x", "right_y",
              "centre_x", "centre_y", "lag_fx", "lag_fy", "lag_m", "skin_fx", "skin_fy", "skin_m")


class Swimmer:
    def __init__(self, centre=(0.8, 0.6), heading: float = np.pi / 2, flow: FlowParameters = FlowParameters(),
                 bell: BellParameters = BellParameters(), rigids: list[RigidBoundary] = (), regulation: bool = True,
                 skin_every: float = 0.005, trace_every: float = 0.0, threads: int = 1,
                 fft_plan: str = "measure") -> None:
        self.flow = flow
        grid = flow.grid()
        self.bell = Bell(grid.h, centre, heading, bell)
        for wall in rigids:
            gap = _min_distance(self.bell.points, wall.points)
            if gap <= 2 * grid.h:  # the two delta kernels would overlap: the wall would hold the bell
                raise ConfigError(f"swimmer: the bell is {gap / D0:.3g} d0 from rigid '{wall.name}', "
                                  f"closer than the kernel width 2h = {2 * grid.h / D0:.3g} d0")
        self.sim = Simulation(grid, Fluid(RHO, flow.mu), flow.step, [self.bell.body], list(rigids), threads=threads,
                              fft_effort=fft_plan, coupling=flow.coupling_scheme, contact=flow.contact)
        self.regulation = regulation
        self.steps_per_quarter = int(round(QUARTER / flow.step))
        # the pressure-skin average and the trace sample every so many periods, whatever dt is
        self.skin_every = max(1, int(round(skin_every * PERIOD / flow.step)))
        self.previous: Action | None = None
        self.records: list[Record] = []
        # optional fine time series (t, centre, heading, both sensors) every `trace_every` periods
        self.trace_every = max(1, int(round(trace_every * PERIOD / flow.step))) if trace_every > 0 else 0
        self.trace: list[np.ndarray] = []

    @property
    def quarter(self) -> int:
        return int(round(self.sim.time / QUARTER)) % 4

    def sense(self) -> tuple[np.ndarray, np.ndarray]:
        """Both sensors now: (Fx, Fy, M) on the swimmer, torque about its mass centre."""
        c = self.bell.centre()
        lag = force_sensors.lagrangian(self.bell, c)
        skin = force_sensors.pressure_skin(self.sim, self.bell, c)
        return lag, skin

    def record_now(self) -> Record:
        """The swimmer as it stands, as if a drift decision had just ended: the row before the first
        decision, so that a state (which needs two rows) exists before anything was decided.
        Its sensors are instantaneous values, not quarter averages."""
        lag, skin = self.sense()
        quarter = (self.quarter - 1) % 4
        return Record(self.sim.time, quarter, int(Action.DRIFT), int(Action.DRIFT), self.bell.key_points(),
                      self.bell.centre(), lag, skin)

    def decide(self, chosen: Action | int) -> Record:
        chosen = Action(chosen)
        quarter = self.quarter
        action = regulate(chosen, quarter, self.previous) if self.regulation else chosen
        self.bell.set_forces(*FORCES[action])
        lag = np.zeros(3)
        skin = np.zeros(3)
        samples = 0
        for k in range(self.steps_per_quarter):
            self.sim.step()
            c = self.bell.centre()
            now_lag = force_sensors.lagrangian(self.bell, c)
            lag += now_lag
            averaged = (k + 1) % self.skin_every == 0
            traced = self.trace_every and self.sim.step_index % self.trace_every == 0
            if averaged or traced:  # one traction evaluation serves both
                now_skin = force_sensors.pressure_skin(self.sim, self.bell, c)
            if averaged:
                skin += now_skin
                samples += 1
            if traced:
                self.trace.append(np.concatenate([[self.sim.time], c, [self.bell.heading()], now_lag, now_skin]))
        record = Record(self.sim.time, quarter, int(action), int(chosen), self.bell.key_points(),
                        self.bell.centre(), lag / self.steps_per_quarter, skin / max(samples, 1))
        self.previous = action
        self.records.append(record)
        return record

    # --- checkpoint --------------------------------------------------------------------------
    def save(self, path) -> Path:
        """Checkpoint: the simulation at `path` (Simulation.save) and the swimmer's own state (flow,
        bell, regulation, sampling, previous action, records, trace) at `path` + '.swimmer.npz'.
        Each file is written atomically; Swimmer.load continues from the pair bit for bit."""
        path = Path(path)
        self.sim.save(path)
        # the resolved step, not only the preset's name: a preset retuned later must not change
        # the step of a run resumed from this checkpoint
        flow = {**asdict(self.flow), "dt": self.flow.step, "coupling": self.flow.coupling_scheme}
        own = {
            "flow": np.array(json.dumps(flow)),
            "bell": np.array(json.dumps(asdict(self.bell.params))),
            "regulation": np.array(self.regulation),
            "skin_every_steps": np.array(self.skin_every),
            "trace_every_steps": np.array(self.trace_every),
            "previous": np.array(-1 if self.previous is None else int(self.previous)),
            "records": np.array([r.as_row() for r in self.records]).reshape(-1, len(ROW_FIELDS)),
            "trace": np.array(self.trace, dtype=float).reshape(len(self.trace), -1 if self.trace else 0),
        }
        buffer = io.BytesIO()
        np.savez(buffer, **own)
        write_bytes(Path(f"{path}.swimmer.npz"), buffer.getvalue())
        return path

    @classmethod
    def load(cls, path) -> "Swimmer":
        """A swimmer continued from Swimmer.save(path): the same bits as if it had never stopped."""
        sim = Simulation.load(path)
        try:
            own = dict(np.load(f"{path}.swimmer.npz", allow_pickle=False))
        except (OSError, ValueError) as e:
            raise SolverInputError(f"{path}.swimmer.npz: not a readable swimmer checkpoint ({e})") from None
        flow = FlowParameters(**json.loads(str(own["flow"])))
        bell = BellParameters(**json.loads(str(own["bell"])))
        step = flow.step
        # Built through __init__ (without rigids, which live in the loaded simulation) so that every
        # attribute the constructor sets exists; then the loaded simulation and its bell take over.
        self = cls(sim.bodies[0].points.mean(axis=0), 0.0, flow, bell, regulation=bool(own["regulation"]),
                   skin_every=int(own["skin_every_steps"]) * step / PERIOD,
                   trace_every=int(own["trace_every_steps"]) * step / PERIOD, threads=sim.threads,
                   fft_plan=sim.fft_effort)
        self.sim = sim
        self.bell.body = sim.bodies[0]
        self.skin_every, self.trace_every = int(own["skin_every_steps"]), int(own["trace_every_steps"])
        previous = int(own["previous"])
        self.previous = None if previous < 0 else Action(previous)
        self.records = [Record.from_row(row) for row in own["records"]]
        self.trace = [row.copy() for row in own["trace"]]
        return self
