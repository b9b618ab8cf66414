"""Actions, the quarter regulation, and the state and reward as pure functions of records."""

import numpy as np
import pytest

from jellymission.errors import ConfigError
from jellymission.swimmer import ROW_FIELDS
from jellymission.swimmer.actions import Action, regulate
from jellymission.swimmer.state import RewardConstants, rewards, states


def test_regulation_keeps_forward_and_glides_otherwise():
    assert regulate(Action.RIGHT, 0, None) == Action.RIGHT
    assert regulate(Action.RIGHT, 1, Action.RIGHT) == Action.DRIFT
    assert regulate(Action.LEFT, 3, Action.FORWARD) == Action.FORWARD
    assert regulate(Action.FORWARD, 1, Action.DRIFT) == Action.DRIFT
    assert regulate(Action.LEFT, 2, Action.DRIFT) == Action.LEFT


@pytest.mark.parametrize("bad", ["A4", "forward", 7])
def test_unknown_action_is_refused(bad):
    with pytest.raises(ConfigError, match="action"):
        Action.parse(bad)


def _rows(centres, headings, quarters, force=(0.0, 0.0, 0.0)):
    rows = []
    for c, h, q in zip(centres, headings, quarters):
        axis = np.array([np.cos(h), np.sin(h)])
        side = np.array([axis[1], -axis[0]])
        apex = c + 0.05 * axis
        left, right = c - 0.05 * side - 0.03 * axis, c + 0.05 * side - 0.03 * axis
        row = dict(zip(ROW_FIELDS, np.zeros(len(ROW_FIELDS))))
        row.update(time=0.5 * len(rows), quarter=q, left_x=left[0], left_y=left[1], apex_x=apex[0], apex_y=apex[1],
                   right_x=right[0], right_y=right[1], centre_x=c[0], centre_y=c[1],
                   lag_fx=force[0], lag_fy=force[1], lag_m=force[2], skin_fx=2 * force[0])
        rows.append([row[k] for k in ROW_FIELDS])
    return np.array(rows)


def test_state_layout_for_both_kinds():
    rows = _rows([np.array([0.5, 0.5]), np.array([0.5, 0.51])], [np.pi / 2, np.pi / 2 + 0.1], [0, 1], (1e-3, 2e-3, 3e-4))
    s15 = states(rows, target=(0.5, 1.0))
    s12 = states(rows, target=(0.5, 1.0), kind="baseline12")
    assert s15.shape == (1, 15) and s12.shape == (1, 12)
    assert s15[0, 6:8] == pytest.approx([0.0, 0.01])  # displacement per decision
    assert s15[0, 8] == pytest.approx(0.49)  # distance
    assert s15[0, 9] == pytest.approx(-0.1)  # target straight up, axis turned 0.1 rad CCW
    assert s15[0, 10] == pytest.approx(0.1)  # axis rotation per step
    assert s15[0, 11:14] == pytest.approx([1e-3, 2e-3, 3e-4])
    assert s15[0, 14] == 2  # the next decision's quarter
    assert np.allclose(s12[0, :11], s15[0, :11]) and s12[0, 11] == 2
    skin = states(rows, target=(0.5, 1.0), sensor="pressure_skin")
    assert skin[0, 11] == pytest.approx(2e-3)


def test_reward_matches_the_formula_and_relabels_with_the_target():
    rows = _rows([np.array([0.5, 0.5]), np.array([0.5, 0.52])], [np.pi / 2] * 2, [0, 1])
    r, done = rewards(rows, target=(0.5, 1.0))
    assert r[0] == pytest.approx(-0.0 + min(100 * 0.02, 3.0) - 0.48)
    assert not done[0]
    r_side, _ = rewards(rows, target=(1.0, 0.52))  # target to the right: theta = -pi/2, little progress
    progress = np.hypot(0.5, 0.02) - 0.5
    assert r_side[0] == pytest.approx(-min((np.pi / 2) ** 2, 3.0) + 100 * progress - 0.5)
    _, done_close = rewards(rows, target=(0.5, 0.54), constants=RewardConstants())
    assert done_close[0]
    r_light, _ = rewards(rows, target=(1.0, 0.52), constants=RewardConstants(heading=0.25))
    assert r_light[0] == pytest.approx(-0.25 * min((np.pi / 2) ** 2, 3.0) + 100 * progress - 0.5)


def test_unknown_sensor_and_state_kind_are_named():
    rows = _rows([np.array([0.5, 0.5])] * 2, [np.pi / 2] * 2, [0, 1])
    with pytest.raises(ConfigError, match="sensor"):
        states(rows, (0, 0), sensor="sonar")
    with pytest.raises(ConfigError, match="state"):
        states(rows, (0, 0), kind="force16")
