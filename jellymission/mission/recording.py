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


def blueprint(domain, fluid: bool = True):
    import rerun.blueprint as rrb

    xmin, ymin, xmax, ymax = domain
    bounds = rrb.VisualBounds2D(x_range=[xmin, xmax], y_range=[-ymax, -ymin])
    maps = [rrb.Spatial2DView(name="map", origin="/", contents=MAP, visual_bounds=bounds)]
    if fluid:
        maps.append(rrb.Spatial2DView(name="vorticity", origin="/", contents=VORTICITY, visual_bounds=bounds))
    series = [rrb.TimeSeriesView(name=name, origin="/", contents=contents) for name, contents in SERIES.items()
              if fluid or name.startswith(("distance", "coverage"))]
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
    rec.save(tmp, default_blueprint=blueprint(world.domain, run.fluid))
    try:
        # the rerun 2D view draws y downwards; one flip at the root puts the world's y up
        rec.log("map", rr.Transform3D(scale=[1.0, -1.0, 1.0]), static=True)
        rec.log("map/world/boundary", rr.LineStrips2D([np.asarray(l.coords) for l in world.boundary_lines],
                                                      colors=GREY, radii=D0 / 40), static=True)
        xmin, ymin, xmax, ymax = world.domain
        rec.log("map/world/domain", rr.LineStrips2D([[[xmin, ymin], [xmax, ymin], [xmax, ymax], [xmin, ymax],
                                                      [xmin, ymin]]], colors=(90, 90, 90), radii=D0 / 80), static=True)
        rec.log("map/start", rr.Points2D([scene.start], colors=GREEN, radii=D0 / 4, labels=["start"]), static=True)
        if scene.target is not None:
            rec.log("map/target", rr.Points2D([scene.target], colors=GOLD, radii=D0 / 3, labels=["target"]), static=True)
        rec.log("summary", rr.TextDocument(json.dumps(summary, indent=1), media_type="text/markdown"), static=True)
        _log_run(rec, run)
        rec.flush()
    finally:
        rec.disconnect()
    os.replace(tmp, path)
    return path


def _log_run(rec, run) -> None:
    import rerun as rr

    log, navigator = run.log, run.episode.navigator
    rows = np.array(log.rows)
    n = len(rows)
    centres = rows[:, [COL["centre_x"], COL["centre_y"]]]
    sensor = "lag" if run.spec.swimmer.sensor == "lagrangian" else "skin"
    forces = rows[:, [COL[f"{sensor}_fx"], COL[f"{sensor}_fy"]]]
    torque = rows[:, COL[f"{sensor}_m"]]
    magnitude = np.hypot(*forces.T)
    # arrows one d0 long at the run's median force, so that they read against the map
    typical = np.nanmedian(magnitude[magnitude > 0]) if np.any(magnitude > 0) else 1.0
    force_scale = D0 / typical
    rewards, distances = transition_rewards(run), goal_distances(log)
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

    for k in range(n):
        rec.set_time("decision", sequence=k)
        rec.set_time("sim_time", duration=float(rows[k, COL["time"]]))
        last = k == n - 1
        if k % REFRESH == 0 or last:
            rec.log("map/trajectory", rr.LineStrips2D([centres[:k + 1]], colors=RED, radii=D0 / 30))
            rec.log("map/seen", rr.Points2D(markers[(log.seen_at >= 0) & (log.seen_at <= k)], colors=BLUE,
                                            radii=D0 / 40))
            state = np.where(blocked_at <= k, 2, np.where(observed_at <= k, 1, 0)).reshape(maze.ny, maze.nx)
            rec.log("map/maze", rr.Image(MAZE_COLOURS[state], color_model="RGB", draw_order=-5.0),
                    rr.Transform3D(translation=[*maze.origin, 0.0], scale=[maze.cell, maze.cell, 1.0]))
        shape = log.shapes[k]
        if len(shape) > 1:
            rec.log("map/swimmer/bell", rr.LineStrips2D([shape], colors=(30, 30, 30), radii=D0 / 60))
        else:
            rec.log("map/swimmer/bell", rr.Points2D(shape, colors=(30, 30, 30), radii=D0 / 5))
        if np.all(np.isfinite(forces[k])):
            rec.log("map/swimmer/force", rr.Arrows2D(origins=[centres[k]], vectors=[forces[k] * force_scale],
                                                     colors=RED, radii=D0 / 50))
            rec.log("series/force/fx", rr.Scalars([forces[k, 0]]))
            rec.log("series/force/fy", rr.Scalars([forces[k, 1]]))
            rec.log("series/torque", rr.Scalars([torque[k]]))
        if k < len(log.modes):
            path = log.paths[k]
            if len(path) >= 2:
                rec.log("map/path", rr.LineStrips2D([path], colors=ORANGE, radii=D0 / 40))
            else:
                rec.log("map/path", rr.Clear(recursive=False))
            if np.all(np.isfinite(log.pilots[k])):
                rec.log("map/pilot", rr.Points2D([log.pilots[k]], colors=MAGENTA, radii=D0 / 6, labels=["pilot"]))
            if np.all(np.isfinite(log.goals[k])):
                rec.log("map/goal", rr.Points2D([log.goals[k]], colors=GOLD, radii=D0 / 6, labels=[log.modes[k]]))
            rec.log("series/coverage", rr.Scalars([log.coverages[k]]))
        if np.isfinite(distances[k]):
            rec.log("series/distance_d0", rr.Scalars([distances[k]]))
        if np.isfinite(rewards[k]):
            rec.log("series/reward", rr.Scalars([rewards[k]]))
        if k + 1 < n and run.fluid:
            # the action applied from this state to the next, drawn at this state
            rec.log("series/action", rr.Scalars([rows[k + 1, COL["action"]]]))
        for text in events.get(k, []):
            rec.log("log/events", rr.TextLog(text, level=rr.TextLogLevel.INFO))
        if k in frames:
            _log_frame(rec, run.scene, frames[k], limit)
    # notes at the first decision (timed, as every row of /log/events must be for the text-log view)
    rec.set_time("decision", sequence=0)
    rec.set_time("sim_time", duration=float(rows[0, COL["time"]]))
    if not run.fluid:
        rec.log("log/events", rr.TextLog("dynamics: kinematic - a planning preview without any fluid",
                                         level=rr.TextLogLevel.WARN))
    else:
        rec.log("log/events", rr.TextLog(f"force arrows: 1 d0 per {typical:.3g} force units",
                                         level=rr.TextLogLevel.DEBUG))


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
