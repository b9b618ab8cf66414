# route-mpc-near: route-mpc's recipe with arrival counted within 0.5 d0 of the target in the map's world,
# half a mission's 1 d0, in the distilling (its world and mpc, the teacher) and in SAC's rollouts. A
# policy trained to the mission's own reach learns to pass the target just inside it; the map's errors
# over the approach then put the real bell just outside, and it swims on (docs/learning.md, "Arriving
# with a margin").
#   jellymission train --recipe missions/recipes/route-mpc-near.yaml --out route-mpc-near.pt
kind: route
datasets: [../campaigns/shipped.h5, ../campaigns/steered.h5, ../campaigns/cruise.h5]
map: ../../jellymission/controllers/shipped/mpc.pt
suite: ../suites/navigation.yaml
families: [single_obstacle, obstacle_field, passage, along_wall, open_water, cave_navigate]
seed: 0
distil: {teacher: mpc}
dyna: {simulated: 1000000, updates: 25}
sac: {gamma: 0.97, lr: 0.0003, prior_alpha: 0.5}
rewards: {reach: 0.05}
