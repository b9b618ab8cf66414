# single_obstacle: the paper's figure 8 - the real swimmer reaches a target straight behind a large
# cylinder (3 d0 across) that it cannot see at the start; the path runs along the cylinder's edge,
# inside the wall effect's 2 d0 range, where the pressure-skin sensor feels the wall.
# d0/16, fast stepping, the 16 d0 box (256^2): about 1 s of CPU per period, some 1 to 2 minutes
# on 2 cores (measured numbers in the README).
name: single_obstacle
kind: navigate
seed: 0
dynamics: fluid
solver: {box: 1.6, resolution: 16, reynolds: 100, stepping: fast}
swimmer: {start: [0.8, 0.25], heading: 90, sensor: pressure_skin}
world:
  obstacles:
    - {circle: {centre: [0.8, 0.72], radius: 0.15}}
target: [0.8, 1.25]
policy: mpc
limits: {periods: 90}
output: {record: true, vorticity_every: 4, checkpoint_every: 5}
