"""The wall-effect study (paper section 3, figures 2(b), 6 and 7): a swimmer choosing A0 throughout,
with a straight side wall parallel to its axis at distance d_w from its mass centre, or none.

Each case runs in its own process (a local pool, or a Dask cluster) and writes its result to
DIR/cases/ (with a sha256 sidecar) as soon as it finishes, so an interrupted study resumes where
it stopped and a damaged case file is run again. One study at a time may use DIR (jellymission.rundir
holds DIR/.lock). The figures' CSV files and PNG plots are made from all cases at the end:

    fig2b_deflection.csv   deflection angle of the axis after t/T = periods, against d_w, per Re
    fig6_signatures.csv    Re = 100, t/T <= 2: |F|, F angle and M against the wall-free run, x drift
    fig7_torque.csv        torque at t/T = 0.1 against d_w, per Re

The wall lies on the swimmer's right (+x) at x = x_c + d_w; positive deflection is
counter-clockwise, i.e. away from the wall. The paper divides torques by the wall-free
torque, but our swimmer is mirror symmetric and its wall-free torque is zero to round-off,
so torques are divided by |F| d0 of the wall-free run at the same instant instead.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from solvers import BlowUpError, RigidBoundary

from ..errors import ConfigError
from ..files import versions, write_text
from ..rundir import check_out, hold, stored_case, write_verified
from ..runs import run_jobs
from ..scales import D0, PERIOD
from ..swimmer.actions import Action
from ..swimmer.swimmer import FlowParameters, Swimmer

TRACE_EVERY = 0.01  # periods between trace samples
START_Y = 0.35  # of the box: room ahead for ten periods


@dataclass(frozen=True)
class Case:
    reynolds: float
    wall_distance: float | None  # in d0; None is the wall-free reference
    periods: float
    resolution: int
    coupling: str | None = None  # None: the stepping preset's (jellymission/swimmer/stepping.py)
    dt: float | None = None
    stepping: str = "reference"

    @property
    def flow(self) -> FlowParameters:
        return FlowParameters(reynolds=self.reynolds, resolution=self.resolution, stepping=self.stepping, dt=self.dt,
                              coupling=self.coupling)

    @property
    def key(self) -> str:
        dw = "free" if self.wall_distance is None else f"dw{self.wall_distance:g}"
        stepping = "" if self.stepping == "reference" else f"_{self.stepping}"
        coupling = "" if self.coupling is None else f"_{self.coupling}"
        dt = "" if self.dt is None else f"_{self.dt:g}"
        return f"re{self.reynolds:g}_{dw}_p{self.periods:g}_r{self.resolution}{stepping}{coupling}{dt}"


def validate(reynolds: Iterable[float], distances: Iterable[float], periods: float, resolution: int,
             coupling: str | None = None, dt: float | None = None, stepping: str = "reference") -> None:
    flow = FlowParameters(resolution=resolution, stepping=stepping, coupling=coupling, dt=dt)
    half_width = 0.5 * D0
    margin = 2 * flow.grid().h  # the wall's and the bell's kernels must not overlap at rest
    for re in reynolds:
        if not (math.isfinite(re) and re > 0):
            raise ConfigError(f"re: Reynolds numbers must be positive, got {re:g}")
    for dw in distances:
        if not math.isfinite(dw) or dw * D0 <= half_width + margin:
            raise ConfigError(f"dw: a wall at {dw:g} d0 overlaps the swimmer (half width 0.5 d0 plus 2 cells)")
        if dw * D0 >= flow.box / 2:
            raise ConfigError(f"dw: a wall at {dw:g} d0 is outside the half box ({flow.box / 2 / D0:g} d0)")
    if periods < 0.25:
        raise ConfigError(f"periods: must be at least 0.25, got {periods:g}")


def run_case(case: Case) -> dict:
    """One swimmer, A0 throughout; returns its trace (t, centre, heading, both sensors)."""
    flow = case.flow
    centre = np.array([flow.box / 2, START_Y * flow.box])
    rigids = []
    if case.wall_distance is not None:
        h = flow.grid().h
        y = np.arange(0.0, flow.box, h / 2)
        rigids.append(RigidBoundary("wall", np.c_[np.full_like(y, centre[0] + case.wall_distance * D0), y]))
    swimmer = Swimmer(centre, np.pi / 2, flow, rigids=rigids, trace_every=TRACE_EVERY)
    try:
        for _ in range(int(round(case.periods * 4))):
            swimmer.decide(Action.FORWARD)
    except BlowUpError as e:
        raise BlowUpError(f"case {case.key}: {e}", e.step, e.time) from None
    return {"case": asdict(case), "trace": np.array(swimmer.trace).tolist()}


def run_study(out: Path, reynolds=(10.0, 100.0, 1000.0), distances=(1.0, 1.5, 2.0, 2.5, 3.0), periods: float = 10.0,
              resolution: int = 16, coupling: str | None = None, dt: float | None = None, workers: int | None = None,
              cluster: str | None = None, progress: Callable[[int, int], None] | None = None,
              stepping: str = "reference") -> dict:
    validate(reynolds, distances, periods, resolution, coupling, dt, stepping)
    out = check_out(Path(out))
    with hold(out, "jellymission wall-study"):
        (out / "cases").mkdir(parents=True, exist_ok=True)
        cases = [Case(float(re), dw, float(periods), resolution, coupling, dt, stepping)
                 for re in reynolds for dw in (None, *map(float, distances))]
        results = {c.key: r for c in cases if (r := stored_case(out, c.key)) is not None}
        todo = [c for c in cases if c.key not in results]
        done = len(results)
        if progress:
            progress(done, len(cases))

        def store(result: dict) -> None:
            nonlocal done
            key = Case(**result["case"]).key
            data = json.dumps(result).encode("utf-8")
            write_verified(out / "cases" / f"{key}.json", data)
            results[key] = json.loads(data)  # the figures see what a resumed study would read back
            done += 1
            if progress:
                progress(done, len(cases))

        run_jobs(run_case, todo, store, workers, cluster)
        return figures(out, cases, results)


def _trace(result: dict) -> dict[str, np.ndarray]:
    a = np.asarray(result["trace"])
    return {"t": a[:, 0] / PERIOD, "x": a[:, 1], "y": a[:, 2], "heading": np.unwrap(a[:, 3]),
            "lagrangian": a[:, 4:7], "pressure_skin": a[:, 7:10]}


def figures(out: Path, cases: list[Case], results: dict[str, dict]) -> dict:
    """Turn the case traces into the three figures' tables and plots."""
    traces = {k: _trace(r) for k, r in results.items()}
    reynolds = sorted({c.reynolds for c in cases})
    distances = sorted({c.wall_distance for c in cases if c.wall_distance is not None})
    def tr(re, dw):
        return traces[replace(cases[0], reynolds=re, wall_distance=dw).key]

    free = {re: tr(re, None) for re in reynolds}

    fig2b = []
    for re in reynolds:
        for dw in [None, *distances]:
            t = tr(re, dw)
            fig2b.append({"re": re, "dw_d0": "inf" if dw is None else dw,
                          "deflection_deg": float(np.degrees(t["heading"][-1] - t["heading"][0])),
                          "x_drift_d0": float((t["x"][-1] - t["x"][0]) / D0)})

    fig6 = []
    re6 = 100.0 if 100.0 in reynolds else reynolds[len(reynolds) // 2]
    ref = free[re6]
    for dw in distances:
        t = tr(re6, dw)
        n = min(len(t["t"]), len(ref["t"]))
        keep = t["t"][:n] <= 2.0
        for sensor in ("lagrangian", "pressure_skin"):
            f, f0 = t[sensor][:n], ref[sensor][:n]
            mag, mag0 = np.hypot(f[:, 0], f[:, 1]), np.hypot(f0[:, 0], f0[:, 1])
            # where the wall-free force vanishes (no muscle load: the Lagrangian sensor reads
            # zero while the bell recoils) ratios and angles are undefined; leave them out
            mag0 = np.where(mag0 > 1e-9 * mag0.max(), mag0, np.nan)
            ang = np.degrees(np.arctan2(f[:, 1], f[:, 0]) - np.arctan2(f0[:, 1], f0[:, 0]))
            ang = np.where(np.isnan(mag0), np.nan, (ang + 180) % 360 - 180)
            for k in np.flatnonzero(keep):
                fig6.append({"re": re6, "dw_d0": dw, "sensor": sensor, "t_over_T": float(t["t"][k]),
                             "force_ratio": float(mag[k] / mag0[k]),
                             "force_angle_change_deg": float(ang[k]),
                             "torque": float(f[k, 2]), "torque_free": float(f0[k, 2]),
                             "torque_over_free_force_d0": float(f[k, 2] / (mag0[k] * D0)),
                             "x_displacement_d0": float((t["x"][k] - t["x"][0]) / D0)})

    fig7 = []
    for re in reynolds:
        t0 = free[re]
        k0 = int(np.argmin(np.abs(t0["t"] - 0.1)))
        for dw in distances:
            t = tr(re, dw)
            for sensor in ("lagrangian", "pressure_skin"):
                f0 = t0[sensor][k0]
                scale = np.hypot(f0[0], f0[1]) * D0
                fig7.append({"re": re, "dw_d0": dw, "sensor": sensor, "t_over_T": float(t["t"][k0]),
                             "torque": float(t[sensor][k0, 2]), "torque_free": float(f0[2]),
                             "torque_over_free_force_d0": float(t[sensor][k0, 2] / scale)})

    for name, rows in (("fig2b_deflection", fig2b), ("fig6_signatures", fig6), ("fig7_torque", fig7)):
        _write_csv(out / f"{name}.csv", rows)
    _plot(out, fig2b, fig6, fig7, reynolds, distances)
    summary = {"provenance": provenance(cases[0].flow), "cases": [asdict(c) for c in cases], "fig2b": fig2b, "fig7": fig7}
    write_text(out / "summary.json", json.dumps(summary, indent=1))
    return summary


def provenance(flow: FlowParameters) -> dict:
    """The resolved model and the package versions, so a figure can be traced to what made it."""
    from ..swimmer.bell import BellParameters

    resolved = {k: v for k, v in asdict(flow).items() if k != "reynolds"}  # Re is per case, in the case list
    return {"bell": asdict(BellParameters()), "flow": resolved, "coupling": flow.coupling_scheme, "dt": flow.step,
            "trace_every_periods": TRACE_EVERY,
            "versions": versions()}


def _write_csv(path: Path, rows: list[dict]) -> None:
    text = io.StringIO()
    w = csv.DictWriter(text, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    write_text(path, text.getvalue())


def _plot(out: Path, fig2b, fig6, fig7, reynolds, distances) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3.6))
    for re in reynolds:
        rows = [r for r in fig2b if r["re"] == re and r["dw_d0"] != "inf"]
        ax.plot([r["dw_d0"] for r in rows], [abs(r["deflection_deg"]) for r in rows], "o-", label=f"Re = {re:g}")
    ax.set_xlabel("$d_w/d_0$")
    ax.set_ylabel(r"$|\varphi|$ / deg after the run")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "fig2b_deflection.png", dpi=130)
    plt.close(fig)

    fig, axes = plt.subplots(2, 4, figsize=(13, 5.5), sharex=True)
    for row, sensor in enumerate(("lagrangian", "pressure_skin")):
        for dw in distances:
            rows = [r for r in fig6 if r["sensor"] == sensor and r["dw_d0"] == dw]
            t = [r["t_over_T"] for r in rows]
            axes[row, 0].plot(t, [r["force_ratio"] for r in rows], label=f"{dw:g}")
            axes[row, 1].plot(t, [r["force_angle_change_deg"] for r in rows])
            axes[row, 2].plot(t, [r["torque_over_free_force_d0"] for r in rows])
            axes[row, 3].plot(t, [r["x_displacement_d0"] for r in rows])
        axes[row, 0].set_ylabel(f"{sensor}\n|F| / |F|no wall")
        axes[row, 1].set_ylabel("F angle change / deg")
        axes[row, 2].set_ylabel("M / (|F|no wall d0)")
        axes[row, 3].set_ylabel("x drift / d0")
    axes[0, 0].legend(title="$d_w/d_0$", fontsize=7)
    for ax in axes[1]:
        ax.set_xlabel("t/T")
    fig.tight_layout()
    fig.savefig(out / "fig6_signatures.png", dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), sharey=True)
    for ax, sensor in zip(axes, ("lagrangian", "pressure_skin")):
        for re in reynolds:
            rows = [r for r in fig7 if r["sensor"] == sensor and r["re"] == re]
            ax.semilogy([r["dw_d0"] for r in rows], [abs(r["torque_over_free_force_d0"]) for r in rows], "o-",
                        label=f"Re = {re:g}")
        ax.set_title(sensor)
        ax.set_xlabel("$d_w/d_0$")
        ax.set_ylabel("|M| / (|F|no wall d0) at t/T = 0.1")
        ax.legend()
    fig.tight_layout()
    fig.savefig(out / "fig7_torque.png", dpi=130)
    plt.close(fig)
