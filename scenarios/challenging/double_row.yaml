# A challenging clutter of 11 blocks for the paper's simulation experiment: an object is removed
# when its map reaches the threshold; a test succeeds if 5 are removed within 30 operations.
# Packed: every block touches its neighbours at the same height, so from above the clutter is one
# flat face; the map peaks on a junction until pushes split the mass.
# Turned -20 deg.

name: challenging_double_row
description: two touching rows of 5 cm cubes, six and five
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: b1, shape: box, class: red, size: [0.05, 0.05, 0.05], position: [0.4338, -0.1089], yaw_deg: -20}
  - {name: b2, shape: box, class: green, size: [0.05, 0.05, 0.05], position: [0.4509, -0.0619], yaw_deg: -20}
  - {name: b3, shape: box, class: yellow, size: [0.05, 0.05, 0.05], position: [0.468, -0.0149], yaw_deg: -20}
  - {name: b4, shape: box, class: blue, size: [0.05, 0.05, 0.05], position: [0.4851, 0.032], yaw_deg: -20}
  - {name: b5, shape: box, class: blue, size: [0.05, 0.05, 0.05], position: [0.5022, 0.079], yaw_deg: -20}
  - {name: b6, shape: box, class: red, size: [0.05, 0.05, 0.05], position: [0.5193, 0.126], yaw_deg: -20}
  - {name: b7, shape: box, class: green, size: [0.05, 0.05, 0.05], position: [0.4807, -0.126], yaw_deg: -20}
  - {name: b8, shape: box, class: yellow, size: [0.05, 0.05, 0.05], position: [0.4978, -0.079], yaw_deg: -20}
  - {name: b9, shape: box, class: yellow, size: [0.05, 0.05, 0.05], position: [0.5149, -0.032], yaw_deg: -20}
  - {name: b10, shape: box, class: blue, size: [0.05, 0.05, 0.05], position: [0.532, 0.0149], yaw_deg: -20}
  - {name: b11, shape: box, class: red, size: [0.05, 0.05, 0.05], position: [0.5491, 0.0619], yaw_deg: -20}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-sim
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
