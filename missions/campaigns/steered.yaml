# A second campaign, for the mixed-data variant: the shipped campaign's layouts and random holds, but
# half of the periods are the `heading` rule's, steering to a goal 4-10 d0 from the start in any
# direction (jellymission/learning/campaign.py, "Steered periods"). Random holds alone seldom swim far
# in a straight line or come out of a turn the way a good controller does; offline learning can only
# rank actions in states the data visits. Episode i draws from default_rng([seed, i]) as in shipped.yaml.
name: steered
seed: 20261216
episodes: 80
decisions: 48
solver: {box: 1.6, resolution: 16, reynolds: 100, stepping: fast}
mix: {open: 1, wall: 1, cylinder: 1}
start: {margin_d0: 4.0}
wall: {distance_d0: [0.75, 3.0], length_d0: 14}
cylinder: {radius_d0: [0.5, 2.0], ahead_d0: [1.5, 5.0], lateral_d0: [-2.0, 2.0], clearance_d0: 0.75}
actions: {weights: [2, 1, 1, 1], hold_periods: [1, 3], steered: 0.5, goal_d0: [4, 10]}
