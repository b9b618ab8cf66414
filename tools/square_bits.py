"""Square-grid solver results, saved to compare two source trees bit for bit (the rectangular boxes
must leave squares untouched): Taylor-Green on 32^2, and the conftest scene (ring, rigid circle, wall,
fringe) on 64^2 with explicit and implicit coupling: fields, pressure, markers, forces, traction.

    PYTHONPATH=OLD_TREE python tools/square_bits.py before.npz OLD_TREE
    PYTHONPATH=NEW_TREE python tools/square_bits.py after.npz NEW_TREE
    python tools/square_bits.py --compare before.npz after.npz
"""
import sys

import numpy as np

if sys.argv[1] == "--compare":
    a, b = np.load(sys.argv[2]), np.load(sys.argv[3])
    bad = sorted(set(a.files) ^ set(b.files)) + [k for k in a.files if k in b.files and not np.array_equal(a[k], b[k])]
    print("identical" if not bad else f"DIFFER: {bad}", len(a.files))
    sys.exit(1 if bad else 0)
sys.path.insert(0, sys.argv[2] + "/tests")
from conftest import ellipse_ring, ring_body

from solvers import (
    Fluid,
    Fringe,
    Grid,
    RigidBoundary,
    Simulation,
    divergence,
    traction_force_torque,
    vorticity,
)

out = {}
L = 2 * np.pi
grid = Grid(32, L); h = grid.h
sim = Simulation(grid, Fluid(1.0, 0.01), 0.05)
xf, xc = grid.faces(), grid.centres()
sim.set_velocity(np.sin(xf)[:, None] * np.cos(xc)[None, :], -np.cos(xc)[:, None] * np.sin(xf)[None, :], project=False)
sim.run(20)
out["tgv_u"], out["tgv_v"] = sim.u.copy(), sim.v.copy()
for coupling in ("explicit", "implicit"):
    grid = Grid(64, 1.0); h = grid.h
    ring = ring_body(ellipse_ring(0.12, 0.08, (0.5, 0.5), h / 2), 50.0, 0.9, 1e-4)
    th = np.linspace(0, 2 * np.pi, int(np.pi * 0.1 / (h / 2)) + 1, endpoint=False)
    circle = RigidBoundary("circle", np.c_[0.2 + 0.05 * np.cos(th), 0.5 + 0.05 * np.sin(th)])
    wy = np.arange(0.0, 1.0, h / 2)
    wall = RigidBoundary("wall", np.c_[np.full_like(wy, 0.8), wy])
    fringe = Fringe(0.85, 1.0, (0.1, 0.0), rate=20.0)
    sim = Simulation(grid, Fluid(1.0, 0.01), 2e-3, [ring], [circle, wall], fringe, coupling=coupling)
    sim.run(40)
    out[f"{coupling}_u"], out[f"{coupling}_v"] = sim.u.copy(), sim.v.copy()
    out[f"{coupling}_p"] = sim.pressure().copy()
    for s in sim.structures:
        out[f"{coupling}_{s.name}_x"] = s.points.copy(); out[f"{coupling}_{s.name}_f"] = s.forces.copy()
    pts = ellipse_ring(0.15, 0.11, (0.5, 0.5), h)
    nrm = (pts - 0.5) / np.linalg.norm(pts - 0.5, axis=1)[:, None]
    f, t = traction_force_torque(sim.u, sim.v, sim.pressure(), h, 0.01, pts, nrm, np.full(len(pts), h), np.array([0.5, 0.5]))
    out[f"{coupling}_traction"] = np.r_[f, t]
    out[f"{coupling}_div"] = divergence(sim.u, sim.v, h); out[f"{coupling}_vort"] = vorticity(sim.u, sim.v, h)
np.savez(sys.argv[1], **out)
print("saved", len(out))
