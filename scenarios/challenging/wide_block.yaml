# A challenging clutter of 11 blocks for the paper's simulation experiment: an object is removed
# when its map reaches the threshold; a test succeeds if 5 are removed within 30 operations.
# Packed: every block touches its neighbours at the same height, so from above the clutter is one
# flat face; the map peaks on a junction until pushes split the mass.
# Square to the camera.

name: challenging_wide_block
description: a 3 x 4 block of 5.5 cm cubes, one corner missing
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: b1, shape: box, class: red, size: [0.055, 0.055, 0.05], position: [0.445, -0.0825]}
  - {name: b2, shape: box, class: green, size: [0.055, 0.055, 0.05], position: [0.445, -0.0275]}
  - {name: b3, shape: box, class: yellow, size: [0.055, 0.055, 0.05], position: [0.445, 0.0275]}
  - {name: b4, shape: box, class: blue, size: [0.055, 0.055, 0.05], position: [0.445, 0.0825]}
  - {name: b5, shape: box, class: blue, size: [0.055, 0.055, 0.05], position: [0.5, -0.0825]}
  - {name: b6, shape: box, class: red, size: [0.055, 0.055, 0.05], position: [0.5, -0.0275]}
  - {name: b7, shape: box, class: green, size: [0.055, 0.055, 0.05], position: [0.5, 0.0275]}
  - {name: b8, shape: box, class: yellow, size: [0.055, 0.055, 0.05], position: [0.5, 0.0825]}
  - {name: b9, shape: box, class: yellow, size: [0.055, 0.055, 0.05], position: [0.555, -0.0825]}
  - {name: b10, shape: box, class: blue, size: [0.055, 0.055, 0.05], position: [0.555, -0.0275]}
  - {name: b11, shape: box, class: red, size: [0.055, 0.055, 0.05], position: [0.555, 0.0275]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-sim
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
