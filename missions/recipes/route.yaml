# route: the route-state policy trained in the period map's world (docs/learning.md, "Model-based SAC"):
# branched rollouts of the shipped map from the campaigns' real histories, on 12 courses of each navigate
# family of the navigation suite (seeds 30000-30011, outside every split), on top of the heading rule.
#   jellymission train --recipe missions/recipes/route.yaml --out route.pt
kind: route
datasets: [../campaigns/shipped.h5, ../campaigns/steered.h5, ../campaigns/cruise.h5]
map: ../../jellymission/controllers/shipped/mpc.pt
suite: ../suites/navigation.yaml
families: [single_obstacle, obstacle_field, passage, along_wall, open_water, cave_navigate]
seed: 0
dyna: {simulated: 1000000, updates: 25}
sac: {gamma: 0.97, lr: 0.0003, prior_alpha: 0.5}
