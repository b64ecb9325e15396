# One failure situation of the affordance map, 11 blocks, under the paper's simulation protocol: an object is removed
# when its map reaches the threshold; a test succeeds if 5 are removed within 30 operations.
# Nine equal cubes in a tight square (turned 20 deg): one flat top to the camera.

name: challenging_grid
description: a 3 x 3 block of touching 4 cm cubes beside a touching pair of tall boxes
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: g1, shape: box, class: red, size: [0.04, 0.04, 0.04], position: [0.4761, -0.1013], yaw_deg: 20}
  - {name: g2, shape: box, class: red, size: [0.04, 0.04, 0.04], position: [0.4624, -0.0637], yaw_deg: 20}
  - {name: g3, shape: box, class: blue, size: [0.04, 0.04, 0.04], position: [0.4487, -0.0261], yaw_deg: 20}
  - {name: g4, shape: box, class: red, size: [0.04, 0.04, 0.04], position: [0.5137, -0.0876], yaw_deg: 20}
  - {name: g5, shape: box, class: red, size: [0.04, 0.04, 0.04], position: [0.5, -0.05], yaw_deg: 20}
  - {name: g6, shape: box, class: blue, size: [0.04, 0.04, 0.04], position: [0.4863, -0.0124], yaw_deg: 20}
  - {name: g7, shape: box, class: red, size: [0.04, 0.04, 0.04], position: [0.5513, -0.0739], yaw_deg: 20}
  - {name: g8, shape: box, class: red, size: [0.04, 0.04, 0.04], position: [0.5376, -0.0363], yaw_deg: 20}
  - {name: g9, shape: box, class: blue, size: [0.04, 0.04, 0.04], position: [0.5239, 0.0013], yaw_deg: 20}
  - {name: p1, shape: box, class: yellow, size: [0.05, 0.04, 0.05], position: [0.5961, 0.1155], yaw_deg: -15}
  - {name: p2, shape: box, class: yellow, size: [0.05, 0.04, 0.05], position: [0.6065, 0.1541], yaw_deg: -15}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-sim
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
