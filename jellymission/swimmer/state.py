"""The agent's state (15 with force feedback, 12 without) and the reward, as pure functions of raw
per-decision records (swimmer.ROW_FIELDS rows), vectorised over an episode so that learning can
relabel targets and mirror episodes without rerunning the fluid.

Row k is the swimmer at the end of decision k. The state at k needs row k-1 too (the velocity
and the axis rotation are per-decision differences), so an episode of K rows gives K-1 states.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from .reward import RewardConstants
from .sensors import check_name
from .swimmer import ROW_FIELDS

COL = {name: i for i, name in enumerate(ROW_FIELDS)}
# the state's columns: the tips and apex relative to the centre, the centre's displacement per decision,
# distance and angle to the target, the axis rotation per decision, the sensed force and torque
# (force15 only) and the quarter of the decision the state is for
STATE_COLUMNS = {
    "force15": ("left_x", "left_y", "apex_x", "apex_y", "right_x", "right_y", "u_x", "u_y", "d", "theta", "omega",
                "fx", "fy", "m", "quarter"),
    "baseline12": ("left_x", "left_y", "apex_x", "apex_y", "right_x", "right_y", "u_x", "u_y", "d", "theta",
                   "omega", "quarter"),
}
STATE_KINDS = {kind: len(columns) for kind, columns in STATE_COLUMNS.items()}
# columns shared by both kinds sit at the same place in each
S = {name: i for i, name in enumerate(STATE_COLUMNS["force15"][:11])}




def padded(rows: np.ndarray) -> np.ndarray:
    """Rows with the first repeated, so that states() gives one state per row: the swimmer starts at rest,
    so its first row stands for its own predecessor (zero velocity and rotation)."""
    rows = np.asarray(rows, float)
    return np.vstack([rows[:1], rows])


def history(rows) -> np.ndarray:
    """The rows so far as a controller reads them, at least two: before the first decision the lone first
    row stands for its own predecessor."""
    rows = np.asarray(rows, float)
    return rows if len(rows) >= 2 else padded(rows)


def _cols(rows: np.ndarray, *names: str) -> np.ndarray:
    return rows[:, [COL[n] for n in names]]


def axis_angle(rows: np.ndarray) -> np.ndarray:
    """Heading of the symmetry axis (centre -> apex), radians."""
    d = _cols(rows, "apex_x", "apex_y") - _cols(rows, "centre_x", "centre_y")
    return np.arctan2(d[:, 1], d[:, 0])


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def geometry(rows: np.ndarray, target) -> tuple[np.ndarray, np.ndarray]:
    """Distance to the target and the signed angle theta from the axis to the centre -> target line
    (counter-clockwise positive), per row."""
    to_target = np.asarray(target, float) - _cols(rows, "centre_x", "centre_y")
    d = np.linalg.norm(to_target, axis=1)
    theta = _wrap(np.arctan2(to_target[:, 1], to_target[:, 0]) - axis_angle(rows))
    return d, theta


def states(rows: np.ndarray, target, kind: str = "force15", sensor: str = "lagrangian") -> np.ndarray:
    """States for rows[1:], shape (K-1, 15) or (K-1, 12)."""
    if kind not in STATE_KINDS:
        raise ConfigError(f"state: must be one of {', '.join(STATE_KINDS)}, got {kind!r}")
    prefix = {"lagrangian": "lag", "pressure_skin": "skin"}[check_name(sensor)]
    centre = _cols(rows, "centre_x", "centre_y")
    keys = _cols(rows, "left_x", "left_y", "apex_x", "apex_y", "right_x", "right_y") - np.tile(centre, 3)
    velocity = np.diff(centre, axis=0)
    d, theta = geometry(rows, target)
    omega = _wrap(np.diff(axis_angle(rows)))
    parts = [keys[1:], velocity, d[1:, None], theta[1:, None], omega[:, None]]
    if kind == "force15":
        parts.append(_cols(rows, f"{prefix}_fx", f"{prefix}_fy", f"{prefix}_m")[1:])
    # the quarter of the decision this state is used for: the one after row k's
    parts.append((_cols(rows, "quarter")[1:] + 1) % 4)
    return np.hstack(parts)


def rewards(rows: np.ndarray, target, constants: RewardConstants = RewardConstants()) -> tuple[np.ndarray, np.ndarray]:
    """Reward and done flag for each transition rows[k-1] -> rows[k]; v is the step's progress towards
    the target (decrease of the distance)."""
    d, theta = geometry(rows, target)
    progress = d[:-1] - d[1:]
    r = (-constants.heading * np.minimum(theta[1:] ** 2, constants.theta_cap)
         + np.clip(constants.a * progress, 0.0, constants.progress_cap)
         - constants.b * d[1:])
    return r, d[1:] < constants.done_distance


def mirror_states(s: np.ndarray, kind: str = "force15") -> np.ndarray:
    """The mirror image of states (reflection x -> -x): the tips swap with x negated; u_x, theta, Omega,
    and for force15 Fx and M, change sign."""
    s = np.asarray(s, float)
    out = s.copy()
    out[:, S["left_x"]], out[:, S["left_y"]] = -s[:, S["right_x"]], s[:, S["right_y"]]
    out[:, S["apex_x"]] = -s[:, S["apex_x"]]
    out[:, S["right_x"]], out[:, S["right_y"]] = -s[:, S["left_x"]], s[:, S["left_y"]]
    for name in ("u_x", "theta", "omega"):
        out[:, S[name]] = -s[:, S[name]]
    if kind == "force15":
        columns = STATE_COLUMNS[kind]
        for name in ("fx", "m"):
            out[:, columns.index(name)] = -s[:, columns.index(name)]
    return out
