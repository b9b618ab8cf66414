# quickstart: the real swimmer (immersed-boundary fluid, d0/16, fast stepping) navigates past one
# obstacle to a target it cannot see at the start. The planner maps the obstacle as it comes into
# view (R = 4 d0) and mpc, the default controller, steers along the A* path pulled taut: it arrives
# at 19.0 T along 8.1 d0 (the heading rule: 33.5 T along 12.8 d0).
# About 50 s of CPU on 2 cores (107 s of wall time beside four other jobs), kernel loading and FFTW
# planning included. Outputs in out/quickstart/: summary.json, trajectory.csv, recording.rrd
# (open it with `rerun out/quickstart/recording.rrd`), map.png.
name: quickstart
kind: navigate
seed: 0
dynamics: fluid
solver: {box: 1.6, resolution: 16, reynolds: 100, stepping: fast}
swimmer: {start: [0.8, 0.3], heading: 90, sensor: pressure_skin}
world:
  obstacles:
    - {circle: {centre: [0.76, 0.66], radius: 0.08}}
target: [0.9, 1.1]
policy: mpc
limits: {periods: 40}
output: {record: true, vorticity_every: 4, checkpoint_every: 5}
