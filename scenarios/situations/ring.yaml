# One failure situation of the affordance map, 11 blocks, under the paper's simulation protocol: an object is removed
# when its map reaches the threshold; a test succeeds if 5 are removed within 30 operations.
# All eleven in one 13 cm square: hub and ring share a height, so the lids bridge them.

name: challenging_ring
description: a hub block ringed by eight touching blocks, two lids lying across hub and ring
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: hub, shape: box, class: blue, size: [0.05, 0.05, 0.04], position: [0.5, 0], yaw_deg: 30}
  - {name: r1, shape: box, class: red, size: [0.04, 0.04, 0.04], position: [0.539, 0.0225], yaw_deg: 30}
  - {name: r2, shape: box, class: blue, size: [0.04, 0.04, 0.04], position: [0.4775, 0.039], yaw_deg: 30}
  - {name: r3, shape: box, class: yellow, size: [0.04, 0.04, 0.04], position: [0.461, -0.0225], yaw_deg: 30}
  - {name: r4, shape: box, class: blue, size: [0.04, 0.04, 0.04], position: [0.5225, -0.039], yaw_deg: 30}
  - {name: r5, shape: box, class: red, size: [0.04, 0.04, 0.04], position: [0.5165, 0.0615], yaw_deg: 30}
  - {name: r6, shape: box, class: blue, size: [0.04, 0.04, 0.04], position: [0.4385, 0.0165], yaw_deg: 30}
  - {name: r7, shape: box, class: yellow, size: [0.04, 0.04, 0.04], position: [0.4835, -0.0615], yaw_deg: 30}
  - {name: r8, shape: box, class: blue, size: [0.04, 0.04, 0.04], position: [0.5615, -0.0165], yaw_deg: 30}
  - {name: lid1, shape: box, class: green, size: [0.05, 0.04, 0.03], position: [0.5303, 0.0175, 0.056], yaw_deg: 30}
  - {name: lid2, shape: box, class: green, size: [0.05, 0.04, 0.03], position: [0.4697, -0.0175, 0.056], yaw_deg: 30}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-sim
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
