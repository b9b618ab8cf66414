# cave_loop: the loop cave (caves/loop.geojson: a square corridor round a pillar, three dead-end
# branches off its corners), explored until the whole closed boundary is seen, then home. A loop is
# where a frontier planner can go round in circles: both ways round lead to the same unseen water.
# d0/16, fast stepping, the tight box solver.box: auto gives for a closed cave (2.7 x 2.76, 432 x 441);
# mpc-walls and the planner's defaults, as in cave_exploration.yaml. The kinematic preview sees it all
# and is home at 307.0 T; `jellymission validate` prints a CPU estimate. In the
# fluid (the explore family's test instance 1001, docs/results.md) mpc-walls was home at 447.25 T
# (mpc 448.5).
name: cave_loop
kind: explore
seed: 0
dynamics: fluid
solver: {resolution: 16, reynolds: 100, stepping: fast}
swimmer: {heading: 90, sensor: pressure_skin}   # the start is the cave file's start point
world:
  cave: caves/loop.geojson
policy: mpc-walls
limits: {periods: 800}
output: {record: false, checkpoint_every: 5}
