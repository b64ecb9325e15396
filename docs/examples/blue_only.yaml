# The scene of docs/writing-trees.md: a tree from the module beside this file (mytrees.py).
# pickcell run docs/examples/blue_only.yaml --allow-import

name: blue_only
description: two blue objects and a red one; only the blue ones are sorted
seed: 7
tree: mytrees:sort_only_blue
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: red_a, shape: box, class: red, size: [0.05, 0.05, 0.04], position: [0.46, 0.055]}
  - {name: blue_a, shape: cylinder, class: blue, size: [0.05, 0.05, 0.05], position: [0.58, -0.08]}
  - {name: blue_b, shape: box, class: blue, size: [0.06, 0.04, 0.045], position: [0.61, 0.09], yaw_deg: 30}
sort: {red: left, blue: right}
policy: dqn
limits: {max_operations: 10, max_failed_lifts_same_object: 3, max_sim_seconds: 60}
