# cave_exploration_kinematic: the kinematic twin of cave_exploration.yaml - the same cave, start and
# planner with `dynamics: kinematic`, a planning preview WITHOUT any fluid (a point swimming
# 0.45 d0/T and turning at most 4.5 degrees per T/4; no actions, forces or flow). It shows the
# route the planner takes and how long the exploration would last.
# Takes about 10 seconds on 2 cores.
name: cave_exploration_kinematic
kind: explore
seed: 0
dynamics: kinematic
swimmer: {heading: 90}
world:
  cave: caves/fork.geojson
limits: {periods: 600}
output: {record: true, checkpoint_every: 25}
