# short-sight: the wall-rich families of the navigation suite with sight cut to 0.5 d0, so that a wall
# is known only when the body touches it (sensing.touch, 0.75 d0) and, before that, only through what the
# sensors feel. It is where force feedback can matter: with 4 d0 of sight the planner has seen every
# wall long before the pressure skin could feel it (docs/suites.md, "Short sight").
#
#   jellymission evaluate --suite missions/suites/short-sight.yaml --split test \
#       force15-pressure_skin force15-lagrangian baseline12 --out DIR
name: short-sight
description: passage, along_wall and cave_navigate with 0.5 d0 of sight; walls are found by touch
defaults:
  solver: {resolution: 16, reynolds: 100, stepping: fast}
  swimmer: {sensor: pressure_skin}
  sensing: {radius: 0.05}
  policy: heading          # replaced by each controller the evaluation runs
  limits: {periods: 60}
  output: {record: false, map: false}
# the navigation suite's seeds, so that each instance is the same mission as there but for sight
splits:
  tuning: {first: 10000, count: 4}
  held_out: {first: 2000, count: 10}
  test: {first: 1000, count: 20}
families:
  passage:
    description: a gap 2.5-4 d0 wide between two obstacles or two wall ends, the target beyond it
    generator: passage
    jitter: {gap_d0: [2.5, 4.0]}
    template: {limits: {periods: 80}}
  along_wall:
    description: a target along a straight wall, the straight line 0.75-1.5 d0 from it
    generator: along_wall
    jitter: {offset_d0: [0.75, 1.5], tilt: [-20, 20]}
    template: {limits: {periods: 60}}
  cave_navigate:
    description: a known target at the far end of a random cave (geometry.caves), the cave unknown
    generator: cave_navigate
    jitter: {corridors: [5, 7]}
    template: {limits: {periods: 250}}
