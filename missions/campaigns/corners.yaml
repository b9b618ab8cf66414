# Corners and corridors, for a period map that reads more of the wall than its nearest point. The other
# campaigns hold single straight walls and cylinders, while a cave's time goes where a bell rounds a
# corridor's bend or turns round in a dead end (docs/results.md, "Where a dead end's time goes"): beside
# a convex corner the wall-reading map under-predicts how far a left turn carries, and the search loops.
# A corner is two 7 d0 arms at 60-120 degrees, its walls 0.75-2.5 d0 from the start (most starts
# outside the angle); a corridor is 2.2-3.2 d0 wide, and half of them end 1.5-5 d0 ahead or behind.
# The repulsion is on, as in missions; half of the periods are the heading rule's towards goals in
# any direction, so that the bell turns against walls as well as along them.
#
#   jellymission collect missions/campaigns/corners.yaml --out missions/campaigns/corners.h5 --workers 2
name: corners
seed: 20261225
episodes: 80
decisions: 64
solver: {box: 1.6, resolution: 16, reynolds: 100, stepping: fast, contact: 1.0}
mix: {corner: 1, corridor: 1}
start: {margin_d0: 4.0}
corner: {angle_deg: [60, 120], distance_d0: [0.75, 2.5], apex_d0: [0.5, 3.0], arm_d0: 7}
corridor: {width_d0: [2.2, 3.2], clearance_d0: 0.75, closed: 0.5, end_d0: [1.5, 5.0], length_d0: 14}
actions: {weights: [2, 1, 1, 1], hold_periods: [1, 3], steered: 0.5, goal_d0: [4, 10]}
