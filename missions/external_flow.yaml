# external_flow: the paper's figure 11 - the real swimmer crosses open water with unknown, randomly
# placed irregular obstacles (a seeded field: the same seed gives the same field; here two of them
# lie across the straight line) to a target 15 d0 away, replanning as each comes into view. The
# planner keeps a wider berth than its default (penalty over 3 d0): a massless bell that touches a
# boundary stays there, since the boundary holds still the fluid the bell moves with.
# d0/16, fast stepping, the 16 d0 box (256^2; the paper's field is about twice as wide): about 1 s
# of CPU per period, some 1 to 3 minutes on 2 cores.
name: external_flow
kind: navigate
seed: 3
dynamics: fluid
solver: {box: 1.6, resolution: 16, reynolds: 100, stepping: fast}
swimmer: {start: [0.25, 0.25], heading: 45, sensor: pressure_skin}
world:
  obstacles:
    - random: {count: 8, radius: [0.07, 0.13], min_gap: 0.3, clearance: 0.3, region: [0.15, 0.15, 1.45, 1.45]}
target: [1.3, 1.35]
planner: {penalty_radius: 0.3, penalty_weight: 12}
policy: mpc
limits: {periods: 120}
output: {record: true, vorticity_every: 4, checkpoint_every: 5}
