"""The run's rerun recording (recording.rrd), written once at the end from what the run kept, so that a
resumed run's recording is the same as an unbroken one's.

Entities (all under /map share the world's coordinates, y up):
  /map/world/boundary, /map/world/domain   every boundary (grey) and the domain's edge, static
  /map/seen                                 the boundary points seen so far (blue)
  /map/maze                                 maze occupancy: blocked (dark), observed free (light blue), unknown (white)
  /map/path, /map/pilot, /map/goal          the planned path, the pilot point and the goal of each decision
  /map/start, /map/target                   static
  /map/trajectory                           the mass centre's track so far (red)
  /map/swimmer/bell                         the bell's markers (fluid) or the kinematic point
  /map/swimmer/force                        the sensed force on the swimmer (Arrows2D, scaled to show)
  /map/vorticity                            the vorticity, colour-mapped, every output.vorticity_every decisions
  /series/{action,reward,distance_d0,coverage,torque,force/fx,force/fy}   time series
  /log/events                               mode changes, full coverage, the force arrows' scale; /summary the final summary

A team's bells each have their own trajectory, bell, force, path, pilot and goal under /map/bells/<k>/ and
their series under /series/bells/<k>/, each bell in its own colour; the map, maze and coverage are shared.
Timelines: `decision` (sequence) and `sim_time` (simulated time, seconds; T = 2 s).

The default layout (`blueprint`): the map, the vorticity beside it (with the boundary, track and bell), one
time-series panel per unit (distance, action, force, torque, reward, coverage), the events and the
summary. Rerun's text-log view shows nothing for an entity that mixes static and timed rows, so every
entity is one or the other (tests/test_mission_run.py reads the recording back and checks it).
"""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np

from ..scales import D0
from ..swimmer.state import COL
from .summary import goal_distances, transition_rewards

APPLICATION = "jellymission"
REFRESH = 4  # decisions between updates of the seen boundary, the maze and the track (each update is a full copy)
GREY, BLUE, RED = (150, 150, 150), (40, 110, 230), (220, 40, 40)
ORANGE, MAGENTA, GREEN, GOLD = (255, 150, 30), (220, 40, 220), (40, 180, 60), (240, 200, 30)
# opaque: rerun 0.47's web viewer showed the transparent pixels of an RGBA image black
# a team's bells, each in its own colour (matplotlib's tab10 without its grey)
PALETTE = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189), (140, 86, 75),
           (227, 119, 194), (188, 189, 34)]
MAZE_COLOURS = np.array([[255, 255, 255], [200, 230, 255], [90, 90, 110]], dtype=np.uint8)


# the panels of the default layout: (name, view, the entities it shows)
MAP = ["/map/**", "- /map/vorticity"]
VORTICITY = ["/map", "/map/vorticity", "/map/world/**", "/map/trajectory", "/map/swimmer/bell", "/map/start",
             "/map/target"]
SERIES = {"distance to the goal (d0)": ["/series/distance_d0"],
          "action (0 A0 forward, 1 A1 right, 2 A2 left, 3 A3 drift)": ["/series/action"],
          "force on the swimmer (fx, fy)": ["/series/force/**"],
          "torque about the mass centre": ["/series/torque"],
          "reward": ["/series/reward"],
          "coverage (0..1)": ["/series/coverage"]}


def blueprint(domain, fluid: bool = True, bells: int = 1):
    import rerun.blueprint as rrb

    xmin, ymin, xmax, ymax = domain
    bounds = rrb.VisualBounds2D(x_range=[xmin, xmax], y_range=[-ymax, -ymin])
    maps = [rrb.Spatial2DView(name="map", origin="/", contents=MAP, visual_bounds=bounds)]
    vorticity = VORTICITY if bells == 1 else [*VORTICITY, "/map/bells/**"]
    if fluid:
        maps.append(rrb.Spatial2DView(name="vorticity", origin="/", contents=vorticity, visual_bounds=bounds))

    def each_bell(contents):  # a team's series of one kind: every bell's
        if bells == 1 or contents == SERIES["coverage (0..1)"]:
            return contents
        return [c.replace("/series/", f"/series/bells/{k}/") for c in contents for k in range(bells)]
    series = [rrb.TimeSeriesView(name=name, origin="/", contents=each_bell(contents))
              for name, contents in SERIES.items() if fluid or name.startswith(("distance", "coverage"))]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(*maps),
            rrb.Vertical(
                *series[:3],
                rrb.Tabs(*series[3:]),
                rrb.Tabs(rrb.TextLogView(name="events", origin="/log"),
                         rrb.TextDocumentView(name="summary", origin="/summary")),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=False,
    )


def write_recording(run, path: Path, summary: dict) -> Path:
    import json

    import rerun as rr

    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    spec, scene = run.spec, run.scene
    world = scene.world
    rec = rr.RecordingStream(APPLICATION, recording_id=f"{spec.name}-seed{spec.seed}")
    rec.save(tmp, default_blueprint=blueprint(world.domain, run.fluid, len(run.log.tracks)))
    try:
        # the rerun 2D view draws y downwards; one flip at the root puts the world's y up
        rec.log("map", rr.Transform3D(scale=[1.0, -1.0, 1.0]), static=True)
        rec.log("map/world/boundary", rr.LineStrips2D([np.asarray(l.coords) for l in world.boundary_lines],
                                                      colors=GREY, radii=D0 / 40), static=True)
        xmin, ymin, xmax, ymax = world.domain
        rec.log("map/world/domain", rr.LineStrips2D([[[xmin, ymin], [xmax, ymin], [xmax, ymax], [xmin, ymax],
                                                      [xmin, ymin]]], colors=(90, 90, 90), radii=D0 / 80), static=True)
        team = len(scene.starts) > 1
        rec.log("map/start", rr.Points2D(scene.starts, colors=GREEN, radii=D0 / 4,
                                         labels=[f"start {k}" if team else "start" for k in range(len(scene.starts))]),
                static=True)
        targets = np.unique([t for t in scene.targets if t is not None], axis=0) if scene.target is not None else []
        if len(targets):
            rec.log("map/target", rr.Points2D(targets, colors=GOLD, radii=D0 / 3, labels=["target"] * len(targets)),
                    static=True)
        rec.log("summary", rr.TextDocument(json.dumps(summary, indent=1), media_type="text/markdown"), static=True)
        _log_run(rec, run)
        rec.flush()
    finally:
        rec.disconnect()
    os.replace(tmp, path)
    return path


def _entities(bell: int, team: bool) -> dict[str, str]:
    """Where bell `bell`'s entities go: a team of one's as they always were; a team's under bells/<k>."""
    if not team:
        return {"trajectory": "map/trajectory", "bell": "map/swimmer/bell", "force": "map/swimmer/force",
                "path": "map/path", "pilot": "map/pilot", "goal": "map/goal", "series": "series"}
    at = f"map/bells/{bell}"
    return {"trajectory": f"{at}/trajectory", "bell": f"{at}/bell", "force": f"{at}/force", "path": f"{at}/path",
            "pilot": f"{at}/pilot", "goal": f"{at}/goal", "series": f"series/bells/{bell}"}


def _log_run(rec, run) -> None:
    import rerun as rr

    log, navigator = run.log, run.episode.navigator
    team = len(log.tracks) > 1
    n = len(log.rows)
    markers = navigator.sensor.markers.points
    maze = navigator.maze
    blocked_at = np.full(maze.size, np.iinfo(np.int64).max)
    seen = log.seen_at >= 0
    np.minimum.at(blocked_at, maze.index(markers[seen]), log.seen_at[seen])
    observed_at = np.where(log.observed_at >= 0, log.observed_at, np.iinfo(np.int64).max)
    frames, limit = _frames(run.frames_dir, n)
    events: dict[int, list[str]] = {}
    for k, text in log.events:
        events.setdefault(k, []).append(text)
    bells = [_Bell(run, i, team) for i in range(len(log.tracks))]
    for k in range(n):
        rec.set_time("decision", sequence=k)
        rec.set_time("sim_time", duration=float(log.rows[k][COL["time"]]))
        last = k == n - 1
        if k % REFRESH == 0 or last:
            rec.log("map/seen", rr.Points2D(markers[(log.seen_at >= 0) & (log.seen_at <= k)], colors=BLUE,
                                            radii=D0 / 40))
            state = np.where(blocked_at <= k, 2, np.where(observed_at <= k, 1, 0)).reshape(maze.ny, maze.nx)
            rec.log("map/maze", rr.Image(MAZE_COLOURS[state], color_model="RGB", draw_order=-5.0),
                    rr.Transform3D(translation=[*maze.origin, 0.0], scale=[maze.cell, maze.cell, 1.0]))
        for bell in bells:
            bell.log(rec, k, k % REFRESH == 0 or last)
        if k < len(log.modes):
            rec.log("series/coverage", rr.Scalars([run.log.tracks[0].coverages[k]]))
        for text in events.get(k, []):
            rec.log("log/events", rr.TextLog(text, level=rr.TextLogLevel.INFO))
        if k in frames:
            _log_frame(rec, run.scene, frames[k], limit)
    # notes at the first decision (timed, as every row of /log/events must be for the text-log view)
    rec.set_time("decision", sequence=0)
    rec.set_time("sim_time", duration=float(log.rows[0][COL["time"]]))
    if not run.fluid:
        rec.log("log/events", rr.TextLog("dynamics: kinematic - a planning preview without any fluid",
                                         level=rr.TextLogLevel.WARN))
    else:
        rec.log("log/events", rr.TextLog(f"force arrows: 1 d0 per {bells[0].typical:.3g} force units",
                                         level=rr.TextLogLevel.DEBUG))


class _Bell:
    """What one bell's entities show at each state: its track, shape, sensed force, path, pilot and goal."""

    def __init__(self, run, i: int, team: bool):
        self.track = track = run.log.tracks[i]
        self.at = _entities(i, team)
        self.colour = PALETTE[i % len(PALETTE)] if team else RED
        self.fluid = run.fluid
        self.rows = rows = np.array(track.rows)
        self.centres = rows[:, [COL["centre_x"], COL["centre_y"]]]
        sensor = "lag" if run.spec.bells[i].sensor == "lagrangian" else "skin"
        self.forces = rows[:, [COL[f"{sensor}_fx"], COL[f"{sensor}_fy"]]]
        self.torque = rows[:, COL[f"{sensor}_m"]]
        magnitude = np.hypot(*self.forces.T)
        # arrows one d0 long at the run's median force, so that they read against the map
        self.typical = np.nanmedian(magnitude[magnitude > 0]) if np.any(magnitude > 0) else 1.0
        self.rewards, self.distances = transition_rewards(run, track), goal_distances(track)

    def log(self, rec, k: int, refresh: bool) -> None:
        import rerun as rr

        at, track = self.at, self.track
        if refresh:
            rec.log(at["trajectory"], rr.LineStrips2D([self.centres[:k + 1]], colors=self.colour, radii=D0 / 30))
        shape = track.shapes[k]
        if len(shape) > 1:
            rec.log(at["bell"], rr.LineStrips2D([shape], colors=(30, 30, 30), radii=D0 / 60))
        else:
            rec.log(at["bell"], rr.Points2D(shape, colors=self.colour, radii=D0 / 5))
        series = at["series"]
        if np.all(np.isfinite(self.forces[k])):
            rec.log(at["force"], rr.Arrows2D(origins=[self.centres[k]], vectors=[self.forces[k] * D0 / self.typical],
                                             colors=self.colour, radii=D0 / 50))
            rec.log(f"{series}/force/fx", rr.Scalars([self.forces[k, 0]]))
            rec.log(f"{series}/force/fy", rr.Scalars([self.forces[k, 1]]))
            rec.log(f"{series}/torque", rr.Scalars([self.torque[k]]))
        if k < len(track.modes):
            path = track.paths[k]
            if len(path) >= 2:
                rec.log(at["path"], rr.LineStrips2D([path], colors=ORANGE, radii=D0 / 40))
            else:
                rec.log(at["path"], rr.Clear(recursive=False))
            if np.all(np.isfinite(track.pilots[k])):
                rec.log(at["pilot"], rr.Points2D([track.pilots[k]], colors=MAGENTA, radii=D0 / 6, labels=["pilot"]))
            if np.all(np.isfinite(track.goals[k])):
                rec.log(at["goal"], rr.Points2D([track.goals[k]], colors=GOLD, radii=D0 / 6, labels=[track.modes[k]]))
        if np.isfinite(self.distances[k]):
            rec.log(f"{series}/distance_d0", rr.Scalars([self.distances[k]]))
        if np.isfinite(self.rewards[k]):
            rec.log(f"{series}/reward", rr.Scalars([self.rewards[k]]))
        if k + 1 < len(self.rows) and self.fluid:
            # the action applied from this state to the next, drawn at this state
            rec.log(f"{series}/action", rr.Scalars([self.rows[k + 1, COL["action"]]]))


def _frames(folder: Path, states: int) -> tuple[dict[int, Path], float]:
    """The vorticity frames by decision, and the colour scale's limit: the 99.5th percentile of |omega|."""
    found = {}
    for file in sorted(folder.glob("vort-*.npy")):
        k = int(file.stem.split("-")[1])
        if k < states:
            found[k] = file
    limit = 1.0
    if found:
        sample = np.concatenate([np.abs(np.load(f).astype(np.float32)).ravel()[::7] for f in found.values()])
        limit = float(np.quantile(sample, 0.995)) or 1.0
    return found, limit


def _log_frame(rec, scene, file: Path, limit: float) -> None:
    import matplotlib
    import matplotlib.image
    import rerun as rr

    w = np.load(file).astype(np.float32)
    colours = matplotlib.colormaps["RdBu_r"]((np.clip(w / limit, -1, 1) + 1) / 2)[..., :3]
    jpeg = io.BytesIO()  # rr.Image.compress would drop the draw order, and the image would hide the map
    matplotlib.image.imsave(jpeg, (colours * 255).astype(np.uint8), format="jpeg", origin="upper",
                            pil_kwargs={"quality": 85})
    image = rr.EncodedImage(contents=jpeg.getvalue(), media_type="image/jpeg", draw_order=-10.0)
    pixel = scene.flow.lengths[1] / w.shape[0]  # rows are y
    rec.log("map/vorticity", image, rr.Transform3D(translation=[*scene.origin, 0.0], scale=[pixel, pixel, 1.0]))
