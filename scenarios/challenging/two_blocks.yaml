# A challenging clutter of 11 blocks for the paper's simulation experiment: an object is removed
# when its map reaches the threshold; a test succeeds if 5 are removed within 30 operations.
# Packed: every block touches its neighbours at the same height, so from above the clutter is one
# flat face; the map peaks on a junction until pushes split the mass.
# Both 4.5 cm high; turned 10 deg.

name: challenging_two_blocks
description: a 2 x 3 block of 5 cm cubes touching a 2 x 2 + 1 block of 4.5 cm cubes
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: b1, shape: box, class: red, size: [0.05, 0.05, 0.045], position: [0.4383, -0.0604], yaw_deg: 10}
  - {name: b2, shape: box, class: green, size: [0.05, 0.05, 0.045], position: [0.4296, -0.0111], yaw_deg: 10}
  - {name: b3, shape: box, class: yellow, size: [0.05, 0.05, 0.045], position: [0.4209, 0.0381], yaw_deg: 10}
  - {name: b4, shape: box, class: blue, size: [0.05, 0.05, 0.045], position: [0.4875, -0.0517], yaw_deg: 10}
  - {name: b5, shape: box, class: blue, size: [0.05, 0.05, 0.045], position: [0.4789, -0.0025], yaw_deg: 10}
  - {name: b6, shape: box, class: red, size: [0.05, 0.05, 0.045], position: [0.4702, 0.0468], yaw_deg: 10}
  - {name: b7, shape: box, class: green, size: [0.045, 0.045, 0.045], position: [0.5348, -0.0459], yaw_deg: 10}
  - {name: b8, shape: box, class: yellow, size: [0.045, 0.045, 0.045], position: [0.5269, -0.0016], yaw_deg: 10}
  - {name: b9, shape: box, class: yellow, size: [0.045, 0.045, 0.045], position: [0.5791, -0.0381], yaw_deg: 10}
  - {name: b10, shape: box, class: blue, size: [0.045, 0.045, 0.045], position: [0.5713, 0.0062], yaw_deg: 10}
  - {name: b11, shape: box, class: red, size: [0.045, 0.045, 0.045], position: [0.5191, 0.0427], yaw_deg: 10}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-sim
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
