# One failure situation of the affordance map, 11 blocks, under the paper's simulation protocol: an object is removed
# when its map reaches the threshold; a test succeeds if 5 are removed within 30 operations.
# Each pair is two equal blocks face to face; `cover` rests on `base` (same colour).

name: challenging_pairs
description: four touching pairs, a red block half on another, and one tall block
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: pair1_1, shape: box, class: red, size: [0.05, 0.05, 0.04], position: [0.3459, -0.1365], yaw_deg: 15}
  - {name: pair1_2, shape: box, class: red, size: [0.05, 0.05, 0.04], position: [0.3941, -0.1235], yaw_deg: 15}
  - {name: pair2_1, shape: box, class: blue, size: [0.04, 0.06, 0.05], position: [0.3627, 0.12], yaw_deg: -30}
  - {name: pair2_2, shape: box, class: blue, size: [0.04, 0.06, 0.05], position: [0.3973, 0.1], yaw_deg: -30}
  - {name: pair3_1, shape: box, class: green, size: [0.045, 0.045, 0.045], position: [0.6445, -0.1272], yaw_deg: 40}
  - {name: pair3_2, shape: box, class: green, size: [0.045, 0.045, 0.045], position: [0.6155, -0.0928], yaw_deg: 40}
  - {name: pair4_1, shape: box, class: yellow, size: [0.06, 0.035, 0.03], position: [0.64, 0.1025]}
  - {name: pair4_2, shape: box, class: yellow, size: [0.06, 0.035, 0.03], position: [0.64, 0.1375]}
  - {name: base, shape: box, class: red, size: [0.06, 0.06, 0.03], position: [0.5, -0.01], yaw_deg: 25}
  - {name: cover, shape: box, class: red, size: [0.05, 0.04, 0.03], position: [0.5094, 0.0054, 0.046], yaw_deg: 25}
  - {name: single, shape: box, class: blue, size: [0.04, 0.04, 0.05], position: [0.51, 0.14]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-sim
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
