"""The heading rule: A0 when the predicted heading error theta - n Omega is small, else the turn that
reduces it (A1 right = clockwise, A2 left)."""

import numpy as np
import pytest

from jellymission.controllers import Controller
from jellymission.controllers.heading import HeadingController
from jellymission.swimmer.state import COL
from jellymission.swimmer.swimmer import ROW_FIELDS


def row(centre, heading_deg, time=0.0):
    r = np.zeros(len(ROW_FIELDS))
    r[COL["time"]] = time
    r[[COL["centre_x"], COL["centre_y"]]] = centre
    a = np.radians(heading_deg)
    r[[COL["apex_x"], COL["apex_y"]]] = np.asarray(centre) + 0.05 * np.array([np.cos(a), np.sin(a)])
    return r


def rows_turning(per_decision_deg, count=5, heading=90.0):
    return np.array([row((0.5, 0.5), heading - (count - 1 - k) * per_decision_deg, 0.5 * k) for k in range(count)])


def test_is_a_controller():
    assert isinstance(HeadingController(), Controller) and HeadingController().name == "heading"


@pytest.mark.parametrize("target, expected", [((0.5, 1.0), 0), ((0.0, 0.9), 2), ((1.0, 0.9), 1)])
def test_turns_towards_the_target_at_rest(target, expected):
    c = HeadingController(threshold_deg=10, lookahead=8)
    rest = np.array([row((0.5, 0.5), 90), row((0.5, 0.5), 90)])
    assert c.act(rest, np.array(target)) == expected


def test_a_turn_already_under_way_is_damped_not_pushed():
    c = HeadingController(threshold_deg=10, lookahead=8)
    target = np.array([0.3, 1.0])  # 22 degrees to the left
    assert c.act(rows_turning(0.0), target) == 2
    # turning left at 4 degrees per decision already: 8 decisions of it overshoot by 10 degrees, so turn right
    assert c.act(rows_turning(4.0), target) == 1
    # and at 2 degrees per decision the prediction is on target: swim forward
    assert c.act(rows_turning(2.0), target) == 0


def test_omega_is_averaged_over_a_period():
    c = HeadingController(threshold_deg=10, lookahead=8)
    wobble = np.array([row((0.5, 0.5), h, 0.5 * k) for k, h in enumerate([90, 92, 88, 92, 90])])
    # the last decision alone turned 2 degrees clockwise (16 degrees predicted over 8 decisions, a left
    # turn), but over the period the axis did not turn: swim on
    assert c.predicted_error(wobble, np.array([0.5, 1.0])) == pytest.approx(0.0, abs=1e-9)
    assert c.act(wobble, np.array([0.5, 1.0])) == 0


def test_needs_two_rows_and_sane_settings():
    with pytest.raises(ValueError):
        HeadingController().act(np.array([row((0.5, 0.5), 90)]), np.array([0.5, 1.0]))
    with pytest.raises(ValueError, match="threshold"):
        HeadingController(threshold_deg=-1)
