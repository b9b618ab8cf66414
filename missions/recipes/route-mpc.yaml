# route-mpc: the route-state policy trained in the period map's world on top of mpc, distilled into a
# network first (learning/distil.py; docs/learning.md, "SAC on top of mpc"), instead of on top of the
# heading rule as `route` is. The same map, campaigns, courses and SAC settings as route.yaml; a tenth
# of the distilling's bells and of SAC's rollouts start just past a course's end, as a bell that missed
# the target (ModelWorld.place, past_end): the first route-mpc, trained without them, swam on out of the box.
#   jellymission train --recipe missions/recipes/route-mpc.yaml --out route-mpc.pt
kind: route
datasets: [../campaigns/shipped.h5, ../campaigns/steered.h5, ../campaigns/cruise.h5]
map: ../../jellymission/controllers/shipped/mpc.pt
suite: ../suites/navigation.yaml
families: [single_obstacle, obstacle_field, passage, along_wall, open_water, cave_navigate]
seed: 0
distil: {teacher: mpc}
dyna: {simulated: 1000000, updates: 25, past_end: 0.1}
sac: {gamma: 0.97, lr: 0.0003, prior_alpha: 0.5}
