# sensing: the wall-rich families of the navigation suite twice, with 0.5 d0 of sight (`_short`) and
# with the full 4 d0 (`_full`). With short sight a wall is known only when the body touches it
# (sensing.touch, 0.75 d0) and, before that, only through what the sensors feel: where force feedback
# can matter. With 4 d0 the planner has seen every wall long before the pressure skin could feel it
# (docs/results.md, "Force feedback and sight").
#
#   jellymission evaluate --suite missions/suites/sensing.yaml --split test \
#       force15-pressure_skin force15-lagrangian baseline12 --out DIR
name: sensing
description: passage, along_wall and cave_navigate with 0.5 d0 of sight and with 4 d0
# contact on (the missions' default, written out because the first records were made before it was):
# here walls are found by touching them, and without the repulsion a bell that touches a wall is held
# by the solver's overlapping kernels (docs/solver.md, "Contact")
defaults:
  solver: {resolution: 16, reynolds: 100, stepping: fast, contact: 1.0}
  swimmer: {sensor: pressure_skin}
  policy: heading          # replaced by each controller the evaluation runs
  limits: {periods: 60}
  output: {record: false, map: false}
# the navigation suite's seeds: instance i of a family is the same mission in both sights, and the same
# as the navigation suite's but for sight
splits:
  tuning: {first: 10000, count: 4}
  held_out: {first: 2000, count: 10}
  test: {first: 1000, count: 20}
families:
  passage_short:
    description: a gap 2.5-4 d0 wide between two obstacles or two wall ends, the target beyond it; 0.5 d0 of sight
    generator: passage
    jitter: {gap_d0: [2.5, 4.0]}
    template: {sensing: {radius: 0.05}, limits: {periods: 80}}
  along_wall_short:
    description: a target along a straight wall, the straight line 0.75-1.5 d0 from it; 0.5 d0 of sight
    generator: along_wall
    jitter: {offset_d0: [0.75, 1.5], tilt: [-20, 20]}
    template: {sensing: {radius: 0.05}, limits: {periods: 60}}
  cave_navigate_short:
    description: a known target at the far end of a random cave, the cave unknown; 0.5 d0 of sight
    generator: cave_navigate
    jitter: {corridors: [5, 7]}
    template: {sensing: {radius: 0.05}, limits: {periods: 250}}
  passage_full:
    description: passage_short's missions with 4 d0 of sight
    generator: passage
    jitter: {gap_d0: [2.5, 4.0]}
    template: {limits: {periods: 80}}
  along_wall_full:
    description: along_wall_short's missions with 4 d0 of sight
    generator: along_wall
    jitter: {offset_d0: [0.75, 1.5], tilt: [-20, 20]}
    template: {limits: {periods: 60}}
  cave_navigate_full:
    description: cave_navigate_short's missions with 4 d0 of sight
    generator: cave_navigate
    jitter: {corridors: [5, 7]}
    template: {limits: {periods: 250}}
