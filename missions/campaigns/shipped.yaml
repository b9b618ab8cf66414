# The campaign the shipped policies are trained from: random-action CFD episodes in open water,
# beside a straight wall and near a cylinder, on the working grid (d0/16, 1.6 box, fast stepping).
#
# Actions: with the pull stroke only the choice at each period's quarter 0 changes the swimmer
# (loads are zero in quarters 2 and 3, regulation forces quarters 1 and 3). So one action is drawn
# (weights below) when the previous hold runs out, and asked for in all four quarters of each
# period of its hold; holds last a whole number of periods, uniform in hold_periods.
# Episode i draws its layout and actions from numpy default_rng([seed, i]): rows do not depend on
# workers or order, and `--resume` with a larger `episodes` grows the campaign without redoing any.
# An episode ends after `decisions`, or early when the bell comes within 2 cells of a rigid
# boundary (contact) or within 1 d0 of the periodic box's edge.
name: shipped
seed: 20240901
episodes: 200           # `--resume` with a larger number grows it
decisions: 48            # 12 periods at most
solver: {box: 1.6, resolution: 16, reynolds: 100, stepping: fast}   # fast on d0/16: implicit, dt = 5e-3
mix: {open: 1, wall: 1, cylinder: 1}   # episode i's kind cycles open, wall, cylinder
start: {margin_d0: 4.0}               # starts at least 4 d0 from the box edge
wall: {distance_d0: [0.75, 3.0], length_d0: 14}   # distance from the start centre; any angle
cylinder: {radius_d0: [0.5, 2.0], ahead_d0: [1.5, 5.0], lateral_d0: [-2.0, 2.0], clearance_d0: 0.75}
actions: {weights: [2, 1, 1, 1], hold_periods: [1, 3]}   # A0 twice as likely: forward swimming reaches far states
