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
    """One bell, or a team of bells, in one Simulation: every bell decides each quarter, and all of them
    swim that quarter together in the same fluid, each feeling the others' wakes.

    `centre` (2,) and `heading` (radians) place one bell; (n, 2) and n headings place a team of n, the
    bells named bell, bell1, bell2, ... Bells repel each other as walls repel them (flow.contact), and a
    start closer than the kernel width to a wall or another bell is refused."""

    def __init__(self, centre=(0.8, 0.6), heading=np.pi / 2, flow: FlowParameters = FlowParameters(),
                 bell: BellParameters = BellParameters(), rigids: list[RigidBoundary] = (), regulation: bool = True,
                 skin_every: float = 0.005, trace_every: float = 0.0, threads: int = 1,
                 fft_plan: str = "measure") -> None:
        self.flow = flow
        grid = flow.grid()
        centres = np.atleast_2d(np.asarray(centre, dtype=float))
        headings = np.broadcast_to(np.asarray(heading, dtype=float), (len(centres),))
        self.bells = [Bell(grid.h, c, float(a), bell, name="bell" if k == 0 else f"bell{k}")
                      for k, (c, a) in enumerate(zip(centres, headings))]
        for k, one in enumerate(self.bells):
            named = "the bell" if len(self.bells) == 1 else f"bell {k}"
            others = [(f"rigid '{w.name}'", w.points) for w in rigids]
            others += [(f"bell {m}", b.points) for m, b in enumerate(self.bells[:k])]
            for what, points in others:
                gap = _min_distance(one.points, points)
                if gap <= 2 * grid.h:  # the two delta kernels would overlap: one would hold the other
                    raise ConfigError(f"swimmer: {named} is {gap / D0:.3g} d0 from {what}, "
                                      f"closer than the kernel width 2h = {2 * grid.h / D0:.3g} d0")
        self.sim = Simulation(grid, Fluid(RHO, flow.mu), flow.step, [b.body for b in self.bells], list(rigids),
                              threads=threads, fft_effort=fft_plan, coupling=flow.coupling_scheme,
                              contact=flow.contact)
        self.regulation = regulation
        self.steps_per_quarter = int(round(QUARTER / flow.step))
        # the pressure-skin average and the trace sample every so many periods, whatever dt is
        self.skin_every = max(1, int(round(skin_every * PERIOD / flow.step)))
        self.previous: list[Action | None] = [None] * len(self.bells)
        self.histories: list[list[Record]] = [[] for _ in self.bells]  # each bell's records
        # optional fine time series per bell (t, centre, heading, both sensors) every `trace_every` periods
        self.trace_every = max(1, int(round(trace_every * PERIOD / flow.step))) if trace_every > 0 else 0
        self.traces: list[list[np.ndarray]] = [[] for _ in self.bells]

    # the one bell of a team of one (what campaigns, studies and the Gymnasium env swim)
    @property
    def bell(self) -> Bell:
        return self.bells[0]

    @property
    def records(self) -> list[Record]:
        return self.histories[0]

    @property
    def trace(self) -> list[np.ndarray]:
        return self.traces[0]

    @property
    def quarter(self) -> int:
        return int(round(self.sim.time / QUARTER)) % 4

    def sense(self, k: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Both sensors of bell k now: (Fx, Fy, M) on it, torque about its mass centre."""
        one = self.bells[k]
        c = one.centre()
        return force_sensors.lagrangian(one, c), force_sensors.pressure_skin(self.sim, one, c)

    def record_now(self, k: int = 0) -> Record:
        """Bell k as it stands, as if a drift decision had just ended: the row before the first
        decision, so that a state (which needs two rows) exists before anything was decided.
        Its sensors are instantaneous values, not quarter averages."""
        lag, skin = self.sense(k)
        quarter = (self.quarter - 1) % 4
        one = self.bells[k]
        return Record(self.sim.time, quarter, int(Action.DRIFT), int(Action.DRIFT), one.key_points(),
                      one.centre(), lag, skin)

    def decide(self, chosen: Action | int) -> Record:
        """The one bell's decision (a team decides with decide_all)."""
        if len(self.bells) != 1:
            raise ValueError(f"decide: this swimmer is a team of {len(self.bells)}; use decide_all")
        return self.decide_all((chosen,))[0]

    def decide_all(self, chosen) -> list[Record]:
        """One quarter of every bell, bell k applying action chosen[k] (after regulation)."""
        chosen = [Action(c) for c in chosen]
        if len(chosen) != len(self.bells):
            raise ValueError(f"decide_all: {len(chosen)} actions for {len(self.bells)} bells")
        quarter = self.quarter
        actions = [regulate(c, quarter, p) if self.regulation else c for c, p in zip(chosen, self.previous)]
        for one, action in zip(self.bells, actions):
            one.set_forces(*FORCES[action])
        n = len(self.bells)
        lag, skin = np.zeros((n, 3)), np.zeros((n, 3))
        samples = 0
        for k in range(self.steps_per_quarter):
            self.sim.step()
            averaged = (k + 1) % self.skin_every == 0
            traced = self.trace_every and self.sim.step_index % self.trace_every == 0
            samples += averaged
            for i, one in enumerate(self.bells):
                c = one.centre()
                now_lag = force_sensors.lagrangian(one, c)
                lag[i] += now_lag
                if averaged or traced:  # one traction evaluation serves both (one pressure serves all bells)
                    now_skin = force_sensors.pressure_skin(self.sim, one, c)
                if averaged:
                    skin[i] += now_skin
                if traced:
                    self.traces[i].append(np.concatenate([[self.sim.time], c, [one.heading()], now_lag, now_skin]))
        records = []
        for i, (one, action, asked) in enumerate(zip(self.bells, actions, chosen)):
            record = Record(self.sim.time, quarter, int(action), int(asked), one.key_points(), one.centre(),
                            lag[i] / self.steps_per_quarter, skin[i] / max(samples, 1))
            self.previous[i] = action
            self.histories[i].append(record)
            records.append(record)
        return records

    # --- checkpoint --------------------------------------------------------------------------
    def save(self, path) -> Path:
        """Checkpoint: the simulation at `path` (Simulation.save) and the swimmer's own state (flow,
        bell, regulation, sampling, previous actions, records, traces) at `path` + '.swimmer.npz'.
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
            "previous": np.array([-1 if p is None else int(p) for p in self.previous]),
        }
        for i, (history, trace) in enumerate(zip(self.histories, self.traces)):
            own[f"records{i}"] = np.array([r.as_row() for r in history]).reshape(-1, len(ROW_FIELDS))
            own[f"trace{i}"] = np.array(trace, dtype=float).reshape(len(trace), -1 if trace else 0)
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
        # Built through __init__ as a team of one without rigids (they live in the loaded simulation), so
        # that every attribute the constructor sets exists; then the loaded simulation and its bodies take
        # over, each with a Bell view of its own.
        self = cls(sim.bodies[0].points.mean(axis=0), 0.0, flow, bell, regulation=bool(own["regulation"]),
                   skin_every=int(own["skin_every_steps"]) * step / PERIOD,
                   trace_every=int(own["trace_every_steps"]) * step / PERIOD, threads=sim.threads,
                   fft_plan=sim.fft_effort)
        self.sim = sim
        self.bells += [Bell(sim.grid.h, body.points.mean(axis=0), 0.0, bell, name=body.name) for body in sim.bodies[1:]]
        for one, body in zip(self.bells, sim.bodies):
            one.body = body
        n = len(self.bells)
        self.skin_every, self.trace_every = int(own["skin_every_steps"]), int(own["trace_every_steps"])
        self.previous = [None if p < 0 else Action(int(p)) for p in np.atleast_1d(own["previous"])]
        self.histories = [[Record.from_row(row) for row in own[f"records{i}"]] for i in range(n)]
        self.traces = [[row.copy() for row in own[f"trace{i}"]] for i in range(n)]
        return self
