# cave_team_kinematic: the kinematic twin of cave_team.yaml - the same cave, three starts and planner
# with `dynamics: kinematic`, a planning preview WITHOUT any fluid (points swimming 0.45 d0/T and
# turning at most 4.5 degrees per T/4; no actions, forces or flow, and the points do not meet). It
# shows how the team splits the cave and how long the exploration would last.
name: cave_team_kinematic
kind: explore
seed: 0
dynamics: kinematic
swimmers:
  - {start: [0.5, 0.45], heading: 90}
  - {start: [0.5, 0.65], heading: 90}
  - {start: [0.5, 0.85], heading: 90}
world:
  cave: caves/fork.geojson
limits: {periods: 400}
output: {record: true, checkpoint_every: 25}
