# Failure case 1 of the paper: objects of similar height and colour close together.
# The best lift point of a static map is on the joint between the two boxes.

name: failure_gathering
description: "two equal-height red boxes touching side by side: the affordance map sees one object"
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: left_box, shape: box, class: red, size: [0.05, 0.05, 0.05], position: [0.5, 0.025]}
  - {name: right_box, shape: box, class: red, size: [0.05, 0.05, 0.05], position: [0.5, -0.025]}
sort: {red: left}
policy: dqn
protocol: pick-and-sort
