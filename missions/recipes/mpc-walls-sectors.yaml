# mpc-walls-sectors: mpc-walls-exact's search on a period map that reads, beside the nearest boundary
# point, the nearest boundary distance in each of 8 sectors round the bell's axis (map.sectors), fitted
# with the corners campaign too: corners and corridors, where the nearest point alone cannot tell a
# corridor or a corner's end from a straight wall.
#   jellymission fit-map --recipe missions/recipes/mpc-walls-sectors.yaml --out mpc-walls-sectors.pt
kind: map
datasets: [../campaigns/shipped.h5, ../campaigns/steered.h5, ../campaigns/cruise.h5, ../campaigns/contact.h5,
           ../campaigns/corners.h5]
seed: 0
map: {history: 3, unroll: 6, members: 5, steps: 4000, walls: true, sectors: 8}
search: {horizon: 24, free: 2, berth: 0.1, berth_to_boundary: true, rest: 0.005}
