# cave_exploration: the paper's figure 13 - the real swimmer explores the fork cave
# (caves/fork.geojson: a narrow entrance, a fork, two dead-end branches) until it has seen the whole
# closed boundary, then swims home to the start. The cave walls are rigid immersed boundaries.
# d0/16, fast stepping, in the tight box solver.box: auto gives a closed cave (2.34 x 3.0, 375 x 480;
# `jellymission validate` prints it with a CPU estimate), mpc-walls-exact (mpc on the period map that
# reads the wall, its berth measured to the seen wall itself: home sooner than mpc-walls in the explore
# family's caves, docs/results.md) and the planner's defaults: at d0dd6d7 it saw the whole boundary at
# 208.75 T and was home at 332.5 T, in 22 minutes of wall time beside two other runs
# (docs/missions/cave_exploration.runs.json has three runs, median home 332.5 T; mpc-walls's at 1252530,
# median 306.5 T, are in cave_exploration.mpc-walls.runs.json and mpc's at 7f94e49 in
# cave_exploration.mpc.runs.json); the heading rule looped along the corridors and was home at 724.75 T.
# Its kinematic twin (cave_exploration_kinematic.yaml) previews the same plan in seconds.
name: cave_exploration
kind: explore
seed: 0
dynamics: fluid
solver: {resolution: 16, reynolds: 100, stepping: fast}
swimmer: {heading: 90, sensor: pressure_skin}   # the start is the cave file's start point
world:
  cave: caves/fork.geojson
policy: mpc-walls-exact
limits: {periods: 800}
output: {record: true, vorticity_every: 8, checkpoint_every: 5}
