# mpc-walls: the period map of missions/recipes/mpc.yaml given the wall as well (map.walls: the nearest
# boundary point in the bell's frame at each period's start), fitted with the contact campaign too, so
# that it has seen bells held, pushed off and slowed by walls with the repulsion on. Same search.
# About 10 minutes on one core.  jellymission fit-map --recipe missions/recipes/mpc-walls.yaml --out mpc-walls.pt
kind: map
datasets: [../campaigns/shipped.h5, ../campaigns/steered.h5, ../campaigns/cruise.h5, ../campaigns/contact.h5]
seed: 0
map: {history: 3, unroll: 6, members: 5, steps: 4000, walls: true}
search: {horizon: 24, free: 2, berth: 0.1}
