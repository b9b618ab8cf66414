# A third campaign, for the period map of the `mpc` controller (jellymission/learning/period_map.py):
# mostly the `heading` rule's periods towards a goal, so that it holds long straight swims and the
# rule's own turns. The shipped and steered campaigns hold few runs of A0 longer than four periods
# (46 and 23 of five and six), and a map fitted to them lets a long straight swim slow down and stop
# in a rollout, where the bell in fact keeps speeding up (0.040 -> 0.061 a period after 3 -> 9
# periods of A0). A sixth of the periods stay random (holds of one or two periods), so the turns
# out of states the rule would not reach are in the data too. Episode i draws from
# default_rng([seed, i]) as in the other campaigns.
name: cruise
seed: 20261217
episodes: 60
decisions: 80            # 20 periods: about 9 d0 of swimming
solver: {box: 1.6, resolution: 16, reynolds: 100, stepping: fast}
mix: {open: 2, wall: 1, cylinder: 1}
start: {margin_d0: 4.0}
wall: {distance_d0: [0.75, 3.0], length_d0: 14}
cylinder: {radius_d0: [0.5, 2.0], ahead_d0: [1.5, 5.0], lateral_d0: [-2.0, 2.0], clearance_d0: 0.75}
actions: {weights: [2, 1, 1, 1], hold_periods: [1, 2], steered: 0.85, goal_d0: [4, 8]}
