# Failure case 2 of the paper: two objects partly overlapping.
# `cover` rests on `base` (its centre over base's top, 1.8 cm / 1.2 cm off centre).

name: failure_covering
description: "a red box resting partly on top of a blue one: the map sees one object and lifts at the boundary"
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: base, shape: box, class: blue, size: [0.06, 0.06, 0.03], position: [0.5, 0]}
  - {name: cover, shape: box, class: red, size: [0.05, 0.05, 0.03], position: [0.518, 0.012, 0.046]}
sort: {red: left, blue: right}
policy: dqn
protocol: pick-and-sort
