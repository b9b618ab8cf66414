# The bell beside walls with the walls' repulsion on (solver.contact 1, as missions run). The three
# campaigns the period map was fitted to end an episode when the bell comes within two cells of a wall,
# and ran without the repulsion, so the map has never seen a bell held, pushed off or slowed by a wall
# (docs/results.md, "Where passages are slow"). With the repulsion on, a bell is pushed off at three
# cells and the episode swims on. Walls 0.75-2 d0 away, cylinders 1.5-3 d0 ahead; half of the periods
# are the heading rule's towards goals in any direction, so that many press on a wall.
#
#   jellymission collect missions/campaigns/contact.yaml --out missions/campaigns/contact.h5 --workers 2
#
# Collected: 60 episodes, 3791 decisions (56 to the decision limit, 4 to the box margin, none at contact);
# the mass centre within 1 d0 of the wall or cylinder in 1480 decisions (39%; shipped.h5: 1278 of 8823,
# and 44 of its 200 episodes ended at contact), closest 0.555 d0.
name: contact
seed: 20261217
episodes: 60
decisions: 64
solver: {box: 1.6, resolution: 16, reynolds: 100, stepping: fast, contact: 1.0}
mix: {wall: 2, cylinder: 1}
start: {margin_d0: 4.0}
wall: {distance_d0: [0.75, 2.0], length_d0: 14}
cylinder: {radius_d0: [0.5, 2.0], ahead_d0: [1.5, 3.0], lateral_d0: [-1.5, 1.5], clearance_d0: 0.75}
actions: {weights: [2, 1, 1, 1], hold_periods: [1, 3], steered: 0.5, goal_d0: [4, 10]}
