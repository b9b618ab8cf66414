# cave_loop: the loop cave (caves/loop.geojson: a square corridor round a pillar, three dead-end
# branches off its corners), explored until the whole closed boundary is seen, then home. A loop is
# where a frontier planner can go round in circles: both ways round lead to the same unseen water.
# d0/16, fast stepping, the tight box solver.box: auto gives for a closed cave (2.7 x 2.76, 432 x 441);
# mpc-walls-exact and the planner's defaults, as in cave_exploration.yaml. The kinematic preview sees it
# all and is home at 307.0 T; `jellymission validate` prints a CPU estimate. In the fluid, at d0dd6d7,
# all seen at 376.75 T and home at 443.75 T in 28 minutes of wall time beside two other runs
# (docs/missions/cave_loop.runs.json); as the explore family's test instance 1001 (docs/results.md)
# home at 424.25 T, mpc-walls at 447.25 T and mpc at 448.5 T.
name: cave_loop
kind: explore
seed: 0
dynamics: fluid
solver: {resolution: 16, reynolds: 100, stepping: fast}
swimmer: {heading: 90, sensor: pressure_skin}   # the start is the cave file's start point
world:
  cave: caves/loop.geojson
policy: mpc-walls-exact
limits: {periods: 800}
output: {record: false, checkpoint_every: 5}
