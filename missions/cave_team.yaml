# cave_team: three bells explore the fork cave together in one fluid (caves/fork.geojson: a narrow
# entrance, a fork, two dead-end branches). Each bell feels the others' wakes; they pool what they
# see into one map and split the frontiers between them, so that no two chase the same open end; a
# bell with nothing left to explore swims home to its own start, and the mission ends when the whole
# boundary is seen and every bell is home. The starts lie up the cave's trunk, 2 d0 apart.
# d0/16, fast stepping, in the tight box solver.box: auto gives the cave; mpc-walls-exact for every bell
# (mpc on the period map that reads the wall, its berth kept from the seen wall and the other bells): at
# d15a966 all seen at 85.5 T and every bell home at 176.5 T; three runs, home at 176.5-227 T, median 200 T
# (docs/missions/cave_team.runs.json; mpc-walls's, median 243.75 T, in cave_team.mpc-walls.runs.json).
# Its kinematic twin (cave_team_kinematic.yaml) previews the same plan in seconds.
name: cave_team
kind: explore
seed: 0
dynamics: fluid
solver: {resolution: 16, reynolds: 100, stepping: fast}
swimmers:
  - {start: [0.5, 0.45], heading: 90}
  - {start: [0.5, 0.65], heading: 90}
  - {start: [0.5, 0.85], heading: 90}
world:
  cave: caves/fork.geojson
policy: mpc-walls-exact
limits: {periods: 400}
output: {record: true, vorticity_every: 8, checkpoint_every: 5}
