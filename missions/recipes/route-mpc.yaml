# route-mpc: the route-state policy trained in the period map's world on top of mpc, distilled into a
# network first (learning/distil.py; docs/learning.md, "SAC on top of mpc"), instead of on top of the
# heading rule as `route` is. The same map, campaigns, courses and SAC settings as route.yaml.
#   jellymission train --recipe missions/recipes/route-mpc.yaml --out route-mpc.pt
kind: route
datasets: [../campaigns/shipped.h5, ../campaigns/steered.h5, ../campaigns/cruise.h5]
map: ../../jellymission/controllers/shipped/mpc.pt
suite: ../suites/navigation.yaml
families: [single_obstacle, obstacle_field, passage, along_wall, open_water, cave_navigate]
seed: 0
distil: {teacher: mpc}
dyna: {simulated: 1000000, updates: 25}
sac: {gamma: 0.97, lr: 0.0003, prior_alpha: 0.5}
