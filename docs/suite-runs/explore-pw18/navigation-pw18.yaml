# Trial (2026-12-25): the navigation suite with the explore family's A* wall penalty at 18 cell steps
# (6 by default): in a dead end bent by 90 degrees the bell pressed on the inner corner on its way back.
#
# navigation: the benchmark suite of jellymission (docs/suites.md). Ten families of seeded missions,
# each with disjoint seed ranges for tuning (choose settings), held-out (choose between variants) and
# test (report, once). Instance i of a split has the seed first + i; its mission is the defaults, then
# the family's template, then what the generator draws from the seed.
#
#   jellymission suite show missions/suites/navigation.yaml --family passage --split test --index 0
#   jellymission evaluate --suite missions/suites/navigation.yaml --split tuning heading mpc --out DIR
#   jellymission evaluate heading mpc --out DIR      # this suite's single_obstacle family, test split
name: navigation
description: where a controller and the planner succeed or fail, family by family, d0/16 fast stepping
defaults:
  solver: {resolution: 16, reynolds: 100, stepping: fast}
  swimmer: {sensor: pressure_skin}
  policy: heading          # replaced by each controller the evaluation runs
  limits: {periods: 60}
  output: {record: false, map: false}
splits:
  tuning: {first: 10000, count: 4}
  held_out: {first: 2000, count: 10}
  test: {first: 1000, count: 10}
families:
  single_obstacle:
    description: the paper's figure 8, a cylinder between start and target (`jellymission evaluate` without --suite)
    generator: single_obstacle
    template: {limits: {periods: 50}}
    splits: {test: {first: 1000, count: 20}}
  obstacle_field:
    description: 5-8 unknown irregular blobs in the 1.6 box, start and target by opposite edges
    generator: obstacle_field
    jitter: {count: [5, 8], radius: [0.05, 0.1], min_gap: 0.25, clearance: 0.25}
    template: {planner: {penalty_radius: 0.3, penalty_weight: 12}, limits: {periods: 90}}
    splits: {tuning: {first: 10000, count: 12}}   # 12: the contact faults are rarer than 1 in 4
  external_flow:
    description: the paper's figure 11, a diagonal crossing of the 1.6 box through a field of unknown irregular
      blobs drawn as missions/external_flow.yaml draws its own (8 asked for, 4-6 fit), start and target by opposite corners
    generator: external_flow
    template: {planner: {penalty_radius: 0.3, penalty_weight: 12}, limits: {periods: 120}}
    splits: {tuning: {first: 10000, count: 6}}
  passage:
    description: a gap 2.5-4 d0 wide between two obstacles or two wall ends, the target beyond it
    generator: passage
    jitter: {gap_d0: [2.5, 4.0]}
    template: {limits: {periods: 80}}
    # 32 tuning instances: the fault of the test split (a wall end bumped at the gap's mouth) showed in
    # 2 of the first 22 tuning and held-out runs
    # 30 test instances: on the first 10, mpc - heading was -11.0 T (failures at the limit) with an
    # interval from -25 to +2. The 32 tuning passages put the paired differences' spread at 16.5 T,
    # too wide for 10 to show a 10 T gain, so seeds 1010-1029 were added afterwards, a fresh sample run
    # with the controllers unchanged (docs/results.md, "Passage: a fresh test sample")
    splits: {tuning: {first: 10000, count: 32}, test: {first: 1000, count: 30}}
  along_wall:
    description: a target along a straight wall, the straight line 0.75-1.5 d0 from it
    generator: along_wall
    jitter: {offset_d0: [0.75, 1.5], tilt: [-20, 20]}
    template: {limits: {periods: 60}}
  open_water:
    description: no obstacles; targets 4-8 d0 away at every bearing from the start heading, behind included,
      in the 3.2 box so that a U-turn fits
    generator: open_water
    jitter: {distance_d0: [4.0, 8.0], sectors: 12}
    template: {limits: {periods: 60}}
  cave_navigate:
    description: a known target at the far end of a random cave (geometry.caves), the cave unknown
    generator: cave_navigate
    jitter: {corridors: [5, 7]}
    template: {limits: {periods: 250}}
  explore:
    description: explore a cave until its whole boundary is seen, then home; the fork and loop caves and three
      random caves on test (T_90, T_total, home time, path length)
    generator: explore
    jitter:
      caves: {1000: ../../../missions/caves/fork.geojson, 1001: ../../../missions/caves/loop.geojson}
      corridors: [5, 7]
      loop: 0.5
    template: {swimmer: {heading: 90}, limits: {periods: 800}, planner: {penalty_weight: 18}}
    splits:
      tuning: {first: 10000, count: 2}
      held_out: {first: 2000, count: 3}
      test: {first: 1000, count: 5}
  explore_team:
    description: the explore family's caves (the same seeds, starts and headings) explored by a team of 2 bells in
      one fluid, the second 2 d0 ahead of the first along the cave; against one bell on the same caves
    generator: explore_team
    jitter:
      caves: {1000: ../../../missions/caves/fork.geojson, 1001: ../../../missions/caves/loop.geojson}
      corridors: [5, 7]
      loop: 0.5
      bells: 2
    template: {swimmer: {heading: 90}, limits: {periods: 800}}
    splits:
      tuning: {first: 10000, count: 2}
      held_out: {first: 2000, count: 3}
      test: {first: 1000, count: 5}
  explore_team3:
    description: the same with a team of 3 bells, 2 d0 apart
    generator: explore_team
    jitter:
      caves: {1000: ../../../missions/caves/fork.geojson, 1001: ../../../missions/caves/loop.geojson}
      corridors: [5, 7]
      loop: 0.5
      bells: 3
    template: {swimmer: {heading: 90}, limits: {periods: 800}}
    splits:
      tuning: {first: 10000, count: 2}
      held_out: {first: 2000, count: 3}
      test: {first: 1000, count: 5}
