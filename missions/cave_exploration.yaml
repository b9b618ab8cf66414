# cave_exploration: the paper's figure 13 - the real swimmer explores the fork cave
# (caves/fork.geojson: a narrow entrance, a fork, two dead-end branches) until it has seen the whole
# closed boundary, then swims home to the start. The cave walls are rigid immersed boundaries.
# d0/16, fast stepping, the 32 d0 box (512^2). With the heading rule the bell loops along the
# corridors: in a fresh run of this file it saw the whole boundary at 538.5 T and was home at 724.75 T.
# That took 111 minutes on 2 cores shared with other jobs (9.2 s a period); with a core to itself a
# period costs about 5 s (`jellymission bench --decision --box 3.2`: 1.31 s a decision), about an hour.
# Its kinematic twin (cave_exploration_kinematic.yaml) previews the same plan in seconds.
name: cave_exploration
kind: explore
seed: 0
dynamics: fluid
solver: {resolution: 16, reynolds: 100, stepping: fast}
swimmer: {heading: 90, sensor: pressure_skin}   # the start is the cave file's start point
world:
  cave: caves/fork.geojson
# a frontier the bell has chased for 60 T without getting closer is dropped (the planner's default,
# 20 T, suits the kinematic preview; with 20 T the fluid swimmer, looping in the corridors, dropped
# the left branch at the fork and came home at 83% coverage)
planner: {patience: 240}
policy: heading
limits: {periods: 800}
output: {record: true, vorticity_every: 8, checkpoint_every: 5}
