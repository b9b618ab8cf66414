"""Flow past a fixed cylinder at Re = 100 (slow: about two minutes at D/32)."""


import cylinder  # tests/cylinder.py, the check's runner (also a script)
import pytest


@pytest.mark.slow
def test_cylinder_re100_strouhal_drag_and_no_slip():
    r = cylinder.run_cylinder(n=512, box=16.0, t_end=120.0)
    print(r)
    # unbounded references: St 0.164-0.166, Cd 1.33-1.40; 6% blockage raises both a little
    assert 0.155 <= r["strouhal"] <= 0.185
    assert 1.25 <= r["mean_drag_coefficient"] <= 1.65
    assert r["shedding_periods_averaged"] >= 5
    assert r["max_boundary_slip_over_U"] < 0.01
    # traction on a contour 3h out misses only the momentum flux through it: within 10%
    assert abs(r["traction_mean_drag_coefficient"] / r["mean_drag_coefficient"] - 1) < 0.10


@pytest.mark.slow
def test_cylinder_coarse_grid_agrees():
    r = cylinder.run_cylinder(n=256, box=16.0, t_end=100.0)
    print(r)
    assert 0.155 <= r["strouhal"] <= 0.185
    assert 1.25 <= r["mean_drag_coefficient"] <= 1.65
