# mpc: the shipped period map (an ensemble of 5 MLPs of one period's turn and travel from the last 3,
# each training window rolled out 6 periods on its own predictions) and the search mpc runs on it.
# About 10 minutes on one core.  jellymission fit-map --recipe missions/recipes/mpc.yaml --out mpc.pt
kind: map
datasets: [../campaigns/shipped.h5, ../campaigns/steered.h5, ../campaigns/cruise.h5]
seed: 0
map: {history: 3, unroll: 6, members: 5, steps: 4000}
search: {horizon: 24, free: 2, berth: 0.1}
