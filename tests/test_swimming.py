"""Swimming checks (slow: tens of seconds to minutes each).

Grid convergence within 10% between d0/16 and d0/32 fails with the paper's muscle loads and
stays a strict expected failure, the honest record of why d0/32 is the reference and d0/16 the
working grid (docs/swimmer.md, "Grid convergence"). "A3 drifts to a near stop" was withdrawn: a massless
bell moves with its fluid, and the test below states what it does instead.
"""

import numpy as np
import pytest

from jellymission.studies.swim import swim
from jellymission.swimmer import FlowParameters, Swimmer
from jellymission.swimmer.actions import Action


@pytest.mark.slow
def test_forward_swimming_is_straight():
    r = swim(Action.FORWARD, periods=10, resolution=16)
    print(r)
    assert abs(r["heading_change_deg"]) < 2.0  # the bell and its loads are mirror symmetric


@pytest.mark.slow
def test_forward_speed_in_the_authors_range():
    # the force scale is calibrated on this number (0.45), so this guards the calibration
    r = swim(Action.FORWARD, periods=10, resolution=16)
    assert 0.3 <= r["speed_d0_per_period"] <= 0.6


@pytest.mark.slow
def test_a1_turns_right_and_a2_left():
    right = swim(Action.RIGHT, periods=4, resolution=16)
    left = swim(Action.LEFT, periods=4, resolution=16)
    assert right["heading_change_deg"] <= -10.0
    assert left["heading_change_deg"] >= 10.0


@pytest.mark.slow
def test_turns_mirror_each_other():
    right = swim(Action.RIGHT, periods=4, resolution=16)
    left = swim(Action.LEFT, periods=4, resolution=16)
    print(right["heading_change_deg"], left["heading_change_deg"])
    assert abs(right["heading_change_deg"]) >= 10.0
    assert right["heading_change_deg"] == pytest.approx(-left["heading_change_deg"], abs=0.05)


@pytest.mark.slow
def test_drift_slows_as_the_fluid_does_faster_when_more_viscous():
    # A massless bell has no drag or inertia of its own: once the loads stop it moves with the
    # fluid round it, so it slows as that fluid's momentum diffuses. Measured fractions of the last
    # A0 period's speed in drift periods 1-4: Re 10 0.62 0.60 0.46 0.40, Re 100 0.81 0.74 0.67 0.57.
    kept = {}
    for reynolds in (10.0, 100.0):
        swimmer = Swimmer(centre=(0.8, 0.4), flow=FlowParameters(resolution=16, reynolds=reynolds))
        axial = [swimmer.bell.centre()[1]]
        for action in [Action.FORWARD] * 16 + [Action.DRIFT] * 16:
            swimmer.decide(action)
            axial.append(swimmer.bell.centre()[1])
        per_period = np.diff(axial[::4])
        drift = per_period[4:] / per_period[3]
        print(reynolds, np.round(drift, 3))
        assert np.all(np.diff(drift) < 0)  # it slows throughout
        kept[reynolds] = drift[-1]
    assert kept[10.0] < kept[100.0] < 1.0


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="d0/32 swims 20% farther than d0/16 over 3 periods, and d0/64 14% farther again")
def test_grid_convergence_of_forward_speed():
    coarse = swim(Action.FORWARD, periods=3, resolution=16)
    fine = swim(Action.FORWARD, periods=3, resolution=32)
    assert abs(fine["speed_d0_per_period"] / coarse["speed_d0_per_period"] - 1) < 0.10
