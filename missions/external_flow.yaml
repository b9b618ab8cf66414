# external_flow: the paper's figure 11 - the real swimmer crosses an open field of unknown, randomly
# placed irregular obstacles (a seeded field: the same seed gives the same field) to a target 25 d0
# away, replanning as each obstacle comes into view.
# d0/16, fast stepping, the 32 d0 box (512^2): about 4 s of CPU per period, some 5 to 10 minutes on
# 2 cores.
name: external_flow
kind: navigate
seed: 3
dynamics: fluid
solver: {resolution: 16, reynolds: 100, stepping: fast}
swimmer: {start: [0.6, 0.6], heading: 45, sensor: pressure_skin}
world:
  domain: [0.0, 0.0, 3.2, 3.2]
  obstacles:
    - random: {count: 8, radius: [0.12, 0.25], min_gap: 0.35, clearance: 0.35,
               region: [0.3, 0.3, 2.9, 2.9]}
target: [2.3, 2.4]
policy: heading
limits: {periods: 200}
output: {record: true, vorticity_every: 8, checkpoint_every: 5}
