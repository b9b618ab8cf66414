# A suite for the tests: two families scaled into the 0.8 box at d0/8, one instance per split, 1 period.
name: tiny
defaults:
  solver: {resolution: 8, reynolds: 100, stepping: fast}
  limits: {periods: 1}
  output: {record: false, map: false}
splits:
  tuning: {first: 10000, count: 1}
  held_out: {first: 2000, count: 1}
  test: {first: 1000, count: 1}
families:
  single_obstacle: {generator: single_obstacle, scale: 0.5}
  passage: {generator: passage, scale: 0.5, jitter: {walls: 1.0}}
