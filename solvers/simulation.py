"""The simulation: fluid state, immersed structures, and the one time-step function.

A step from t^n to t^{n+1} = t^n + dt:
  1. elastic bodies compute their spring, hinge and load forces at X^n, and, with contact on, the
     rigid boundaries' short-range repulsion on markers within a few cells of them and the same
     repulsion between two bodies (contact.py);
  2. rigid boundaries compute their feedback forces from u^n at their markers;
  3. one fused pass builds r = u^n + dt (-AB2 advection + nu/2 L u^n + fringe);
  4. all Lagrangian forces are spread into r (times dt/rho); with coupling="predicted" the elastic
     bodies' force is first made implicit with the markers' velocity predicted as J r;
  5. the FFT solve applies the implicit viscous half and projects: u^{n+1};
  6. with coupling="implicit", the elastic bodies' linearised force change over the step is
     solved for with the markers' new velocity (coupling.py) and given to the fluid by a
     second projection;
  7. elastic markers move with the new velocity: X^{n+1} = X^n + dt J(X^n) u^{n+1}.
Explicit coupling keeps the step at two FFT pairs and a few Numba passes, but stiff bodies
limit dt (as h^2.5 for bending); implicit coupling costs two more FFT pairs and one dense
solve per body, and leaves dt to the fluid. The rigid feedback needs no stiffness either way.
coupling="predicted" is implicit coupling with one projection, what the `fast` preset uses: the
markers' velocity without their own force is predicted from the right-hand side instead of solved
for, and the body's whole force is spread before the one solve (_predicted_elastic). On d0/16 at
dt = 5e-3 it passes the stepping check as the two-solve scheme does, each row within 0.9 points of
it (tools/stepping_check.py), for 0.6 of its step.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from . import plans
from .contact import CELLS as CONTACT_CELLS
from .contact import Contact, push_apart
from .coupling import ImplicitElastic
from .delta import interpolate, spread
from .errors import BlowUpError, LeftBoxError, SolverInputError
from .flow import Fringe, momentum_rhs
from .grid import Grid
from .poisson import Projector
from .rigid import RigidBoundary
from .structure import ElasticBody, Loads, advance

CHECKPOINT_VERSION = 1
# "predicted" is the one-solve variant of "implicit": see Simulation._predicted_elastic
COUPLINGS = ("explicit", "implicit", "predicted")


@dataclass(frozen=True)
class Fluid:
    rho: float
    mu: float

    def __post_init__(self) -> None:
        if not (np.isfinite(self.rho) and self.rho > 0):
            raise SolverInputError(f"fluid.rho: must be positive, got {self.rho!r}")
        if not (np.isfinite(self.mu) and self.mu > 0):
            raise SolverInputError(f"fluid.mu: must be positive (Reynolds number finite), got {self.mu!r}")

    @property
    def nu(self) -> float:
        return self.mu / self.rho


class Simulation:
    def __init__(
        self,
        grid: Grid,
        fluid: Fluid,
        dt: float,
        bodies: Sequence[ElasticBody] = (),
        rigids: Sequence[RigidBoundary] = (),
        fringe: Fringe | None = None,
        threads: int = 1,
        cfl_limit: float = 1.0,
        fft_effort: str = "measure",
        coupling: str = "explicit",
        contact: float = 0.0,
        _wisdom: tuple[bytes, ...] | None = None,
    ) -> None:
        if not (np.isfinite(dt) and dt > 0):
            raise SolverInputError(f"dt: must be positive, got {dt!r}")
        self.grid, self.fluid, self.dt = grid, fluid, float(dt)
        if coupling not in COUPLINGS:
            raise SolverInputError(f"coupling: must be one of {', '.join(COUPLINGS)}, got {coupling!r}")
        self.coupling = coupling
        self.bodies = list(bodies)
        self.rigids = list(rigids)
        names = [s.name for s in self.structures]
        if len(set(names)) != len(names):
            raise SolverInputError(f"structures: names must be unique, got {names}")
        for s in self.structures:
            grid.check_inside(s.points, f"{type(s).__name__} '{s.name}'")
        self.fringe = fringe
        # one FFTW thread by default: with a second thread a step is ~25% faster on an idle
        # machine but several times slower when the cores are shared (process pools, a busy
        # laptop), since FFTW's threads wait for each other at every transform
        self.threads = int(threads)
        if self.threads < 1:
            raise SolverInputError(f"threads: must be >= 1, got {threads}")
        self.fft_effort = fft_effort
        self.cfl_limit = float(cfl_limit)
        nx = grid.nx
        shape = grid.shape
        if fringe is None:
            self._fringe_u = np.zeros(nx)
            self._fringe_v = np.zeros(nx)
            self._free_stream = (0.0, 0.0)
        else:
            self._fringe_u, self._fringe_v = fringe.profiles(grid, self.dt)
            self._free_stream = (float(fringe.velocity[0]), float(fringe.velocity[1]))
        try:
            self._projector = Projector(grid, fluid.nu, self.dt, self.threads, fft_effort, _wisdom)
        except ValueError as e:
            raise SolverInputError(str(e)) from None
        self._current = 0
        self.nold_u = np.zeros(shape)
        self.nold_v = np.zeros(shape)
        self.step_index = 0
        if self.rigids:
            unit_u, unit_v = np.zeros(shape), np.zeros(shape)
            for w in self.rigids:
                spread(unit_u, unit_v, w.points, np.ones_like(w.points), grid.h, 1.0)
            for w in self.rigids:
                w.prepare(unit_u, unit_v, grid.h)
        # what the step reads each time, made once: the step builds no list, dict or array of its own
        self._marker_velocity = [np.zeros_like(b.points) for b in self.bodies]
        self._moved = [np.empty_like(b.points) for b in self.bodies]
        self._top = np.zeros((2, grid.ny))  # the right-hand side pass's running maxima of |u| and |v|
        # the bodies whose elastic force implicit coupling takes at the end of the step, and the rest
        self._stiff = [b for b in self.bodies if len(b.springs) or len(b.hinges)] if coupling != "explicit" else []
        self._implicit = [ImplicitElastic(b, grid.h, grid.lengths, self.dt, fluid.rho) for b in self._stiff]
        self._others = [s for s in self.structures if all(s is not b for b in self._stiff)]
        self._stiff_velocity = [self._marker_velocity[self.bodies.index(b)] for b in self._stiff]
        # the two-solve coupling spreads each stiff body's loads where its whole force would go: its
        # place among the structures (the order of the sums into r), -1 for the rest
        self._load_slot = [next((k for k, b in enumerate(self._stiff) if b is s), -1) for s in self.structures]
        if not (np.isfinite(contact) and contact >= 0):
            raise SolverInputError(f"contact: must be >= 0 (0: off), got {contact!r}")
        self.contact = float(contact)
        self.contact_steps = 0  # steps in which the repulsion pushed a marker: 0 means it changed no bit
        self._contact = (Contact(np.vstack([w.points for w in self.rigids]), grid.h, self.contact)
                         if self.contact > 0 and self.rigids and self.bodies else None)
        # bodies repel each other as walls repel them (a team of bells); the counts are per body
        n = len(self.bodies)
        self._pairs = [(i, j) for i in range(n) for j in range(i + 1, n)] if self.contact > 0 else []
        self._reach = CONTACT_CELLS * grid.h
        self._pushed = np.zeros(n, dtype=bool)  # this step: was body k pushed (by a wall or a body)?
        self.body_contact_steps = np.zeros(n, dtype=np.int64)  # steps in which body k was pushed
        self.between_steps = 0  # steps in which two bodies pushed each other apart

    # --- state -----------------------------------------------------------------------------
    @property
    def structures(self) -> list:
        return [*self.bodies, *self.rigids]

    @property
    def u(self) -> np.ndarray:
        return self._projector.fields[self._current][0]

    @property
    def v(self) -> np.ndarray:
        return self._projector.fields[self._current][1]

    @property
    def time(self) -> float:
        return self.step_index * self.dt

    def set_velocity(self, u: np.ndarray, v: np.ndarray, project: bool = True) -> None:
        """Set the velocity field; by default project it so the initial state is divergence free."""
        buf = self._projector.fields[self._current]
        buf[0], buf[1] = u, v
        if project:
            self._projector.solve(self._current, viscous=False)

    def pressure(self) -> np.ndarray:
        """Cell-centred pressure of the last step (zero box mean); read-only, valid until the next call."""
        return self._projector.pressure(self.fluid.rho)

    # --- the time step ---------------------------------------------------------------------
    def step(self) -> None:
        h, dt, rho = self.grid.h, self.dt, self.fluid.rho
        t = self.time
        u, v = self.u, self.v
        # 1. elastic forces at X^n (one kernel: springs, hinges and muscle loads), then contact
        for b in self.bodies:
            b.compute_forces(t)
        if self._contact is not None or self._pairs:
            self._repel()
        # 2. rigid feedback from u^n at the rigid markers
        for w in self.rigids:
            w.feedback(u, v, h, dt, rho)
        # 3. r = u^n + dt (-AB2 advection + nu/2 L u^n + fringe); the pass also finds max |u^n|, |v^n|
        nxt = 1 - self._current
        r = self._projector.fields[nxt]
        a, b_ = (1.5, 0.5) if self.step_index > 0 else (1.0, 0.0)
        umax, vmax = momentum_rhs(u, v, self.nold_u, self.nold_v, a, b_, h, dt, self.fluid.nu,
                                  self._fringe_u, self._fringe_v, *self._free_stream, r[0], r[1], self._top)
        self._check(umax, vmax)
        # 4. the Lagrangian forces into r
        if self.coupling == "predicted":
            self._predicted_elastic(r)
        elif self.coupling == "implicit":
            loads = [b.load_forces(t) for b in self._stiff]
            for s, k in zip(self.structures, self._load_slot):
                self._spread(s, s.forces if k < 0 else loads[k], r)
        else:
            for s in self.structures:
                self._spread(s, s.forces, r)
        # 5. viscous half and projection: u^{n+1}
        self._projector.solve(nxt)
        # 6. the two-solve implicit coupling's elastic forces, through a second projection
        if self.coupling == "implicit" and self._stiff:
            self._implicit_elastic(loads, nxt)
        self._current = nxt
        # 7. X^{n+1} = X^n + dt J(X^n) u^{n+1}, checked before the markers move
        u, v = self.u, self.v
        g = self.grid
        for b, vel, moved in zip(self.bodies, self._marker_velocity, self._moved):
            speed, inside = advance(u, v, b.points, h, dt, g.lx, g.ly, vel, moved)
            self._check_body(b, speed, inside)
            b.points[:] = moved
        self.step_index += 1

    def _repel(self) -> None:
        """Step 1's contact (contact.py): the walls' repulsion on each body, then every two bodies' within
        reach, pair by pair in order; counted per body, and for the step."""
        self._pushed[:] = False
        if self._contact is not None:
            for k, b in enumerate(self.bodies):
                self._pushed[k] = self._contact.add(b.points, b.forces) > 0
        met = False
        for i, j in self._pairs:
            a, b = self.bodies[i], self.bodies[j]
            na, nb = push_apart(a.points, b.points, a.forces, b.forces, self._reach, self.contact)
            self._pushed[i] |= na > 0
            self._pushed[j] |= nb > 0
            met |= (na + nb) > 0
        self.between_steps += met
        self.contact_steps += self._pushed.any()
        self.body_contact_steps += self._pushed

    def _spread(self, s, forces: np.ndarray, r: np.ndarray) -> None:
        """r += dt / rho times the structure's forces spread; a rigid boundary's stencils are fixed."""
        if isinstance(s, RigidBoundary):
            s.spread(r[0], r[1], self.grid.h, self.dt / self.fluid.rho)
        else:
            spread(r[0], r[1], s.points, forces, self.grid.h, self.dt / self.fluid.rho)

    def _predicted_elastic(self, r: np.ndarray) -> None:
        """The one-solve implicit coupling: the markers' velocity without their own force is
        predicted as J r (the right-hand side with every other structure's force spread, neither
        viscous-solved nor projected) instead of solved for, and the body's whole force (loads and
        elastic) goes through the prediction of coupling.py, so one projection serves the step.
        Spreads every structure's force into r; the bodies' forces become what the fluid receives."""
        h, dt, rho = self.grid.h, self.dt, self.fluid.rho
        for s in self._others:
            self._spread(s, s.forces, r)
        for b, implicit, vel in zip(self._stiff, self._implicit, self._stiff_velocity):
            interpolate(r[0], r[1], b.points, h, vel)
            implicit.force(b.forces, vel, b.forces)
            spread(r[0], r[1], b.points, b.forces, h, dt / rho)

    def _implicit_elastic(self, loads: list[np.ndarray], nxt: int) -> None:
        """Add the stiff bodies' implicit elastic forces to the fluid just solved (without them) into
        fields[nxt]. The other buffer (u^n) is free by now and holds their field."""
        h, dt, rho = self.grid.h, self.dt, self.fluid.rho
        new = self._projector.fields[nxt]
        spare = self._projector.fields[1 - nxt]
        spare[:] = 0.0
        for b, implicit, load, vel in zip(self._stiff, self._implicit, loads, self._stiff_velocity):
            interpolate(new[0], new[1], b.points, h, vel)
            elastic = implicit.force(b.forces - load, vel, np.empty_like(load))
            b.forces[:] = load + elastic  # what the fluid receives this step, for the sensors
            spread(spare[0], spare[1], b.points, elastic, h, dt / rho)
        self._projector.solve(1 - nxt, accumulate=True)
        new += spare

    def _check(self, umax: float, vmax: float) -> None:
        if not (np.isfinite(umax) and np.isfinite(vmax)):
            raise BlowUpError(
                f"solution blew up: velocity is not finite at step {self.step_index} (t = {self.time:.6g})",
                self.step_index, self.time)
        cfl = max(umax, vmax) * self.dt / self.grid.h
        if cfl > self.cfl_limit:
            raise BlowUpError(
                f"solution blew up: CFL = {cfl:.3g} > {self.cfl_limit:g} at step {self.step_index} "
                f"(t = {self.time:.6g}, max |u| = {max(umax, vmax):.3g})", self.step_index, self.time)

    def _check_body(self, b: ElasticBody, speed: float, inside: bool) -> None:
        if not np.isfinite(speed):
            raise BlowUpError(f"solution blew up: body '{b.name}' marker velocity is not finite at step "
                              f"{self.step_index} (t = {self.time:.6g})", self.step_index, self.time)
        cfl = speed * self.dt / self.grid.h
        if cfl > self.cfl_limit:
            raise BlowUpError(f"solution blew up: body '{b.name}' markers move at CFL = {cfl:.3g} > "
                              f"{self.cfl_limit:g} at step {self.step_index} (t = {self.time:.6g})",
                              self.step_index, self.time)
        if not inside:
            g = self.grid
            where = f"[0, {g.lx:g})^2" if g.square else f"[0, {g.lx:g}) x [0, {g.ly:g})"
            raise LeftBoxError(f"body '{b.name}' left the box {where} at step "
                              f"{self.step_index} (t = {self.time:.6g})", self.step_index, self.time)

    def run(self, steps: int, callback: Callable[["Simulation"], None] | None = None, every: int = 1) -> None:
        """Advance `steps` steps, calling callback(sim) after every `every`-th one (progress, sensing)."""
        for k in range(int(steps)):
            self.step()
            if callback is not None and (k + 1) % every == 0:
                callback(self)

    # --- checkpoint ------------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> Path:
        """Write every array needed to continue bit for bit, atomically (temporary file, then rename)."""
        path = Path(path)
        data: dict[str, np.ndarray] = {
            "version": np.array(CHECKPOINT_VERSION),
            # (nx, Lx, ny): h = Lx / nx exactly as it was built; version-1 files without ny are square
            "grid": np.array([self.grid.nx, self.grid.length, self.grid.ny]),
            "fluid": np.array([self.fluid.rho, self.fluid.mu]),
            "dt": np.array(self.dt), "threads": np.array(self.threads), "cfl_limit": np.array(self.cfl_limit),
            "fft_effort": np.array(self.fft_effort), "coupling": np.array(self.coupling), "fftw_wisdom": plans.pack(self._projector.wisdom),
            "contact": np.array(self.contact), "contact_steps": np.array(self.contact_steps),
            "body_contact_steps": self.body_contact_steps, "between_steps": np.array(self.between_steps),
            "step_index": np.array(self.step_index),
            "u": self.u, "v": self.v, "nold_u": self.nold_u, "nold_v": self.nold_v,
        }
        if self.fringe is not None:
            f = self.fringe
            data["fringe"] = np.array([f.x0, f.x1, f.velocity[0], f.velocity[1], f.rate])
        for k, b in enumerate(self.bodies):
            data[f"body{k}.name"] = np.array(b.name)
            for fl in fields(ElasticBody):
                if fl.name not in ("name", "loads"):
                    data[f"body{k}.{fl.name}"] = getattr(b, fl.name)
            for fl in fields(Loads):
                data[f"body{k}.loads.{fl.name}"] = np.asarray(getattr(b.loads, fl.name))
        for k, w in enumerate(self.rigids):
            data[f"rigid{k}.name"] = np.array(w.name)
            data[f"rigid{k}.points"] = w.points
            data[f"rigid{k}.velocity"] = np.asarray(w.velocity)
            data[f"rigid{k}.slip"] = w.slip
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, **data)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> "Simulation":
        try:
            z = dict(np.load(path, allow_pickle=False))
        except (OSError, ValueError) as e:
            raise SolverInputError(f"{path}: not a readable checkpoint ({e})") from None
        if int(z.get("version", -1)) != CHECKPOINT_VERSION:
            raise SolverInputError(f"{path}: checkpoint version {z.get('version')} is not {CHECKPOINT_VERSION}")
        g = z["grid"]
        grid = Grid(int(g[0]), float(g[1]), int(g[2]) if len(g) > 2 else None)
        fluid = Fluid(float(z["fluid"][0]), float(z["fluid"][1]))
        fringe = None
        if "fringe" in z:
            x0, x1, fu, fv, rate = z["fringe"]
            fringe = Fringe(float(x0), float(x1), (float(fu), float(fv)), float(rate))
        bodies, rigids = [], []
        k = 0
        while f"body{k}.name" in z:
            kw = {fl.name: z[f"body{k}.{fl.name}"] for fl in fields(ElasticBody) if fl.name not in ("name", "loads")}
            lk = {fl.name: z[f"body{k}.loads.{fl.name}"] for fl in fields(Loads)}
            lk["frequency"], lk["phase"] = float(lk["frequency"]), float(lk["phase"])
            bodies.append(ElasticBody(name=str(z[f"body{k}.name"]), loads=Loads(**lk), **kw))
            k += 1
        k = 0
        while f"rigid{k}.name" in z:
            rigids.append(RigidBoundary(str(z[f"rigid{k}.name"]), z[f"rigid{k}.points"],
                                        tuple(float(c) for c in z[f"rigid{k}.velocity"]), z[f"rigid{k}.slip"]))
            k += 1
        sim = cls(grid, fluid, float(z["dt"]), bodies, rigids, fringe, threads=int(z["threads"]),
                  cfl_limit=float(z["cfl_limit"]), fft_effort=str(z["fft_effort"]),
                  coupling=str(z.get("coupling", "explicit")), contact=float(z.get("contact", 0.0)),
                  _wisdom=plans.unpack(z["fftw_wisdom"]))
        sim.set_velocity(z["u"], z["v"], project=False)
        sim.nold_u[:] = z["nold_u"]
        sim.nold_v[:] = z["nold_v"]
        sim.step_index = int(z["step_index"])
        sim.contact_steps = int(z.get("contact_steps", 0))
        sim.body_contact_steps[:] = z.get("body_contact_steps", np.zeros(len(bodies), dtype=np.int64))
        sim.between_steps = int(z.get("between_steps", 0))
        return sim
