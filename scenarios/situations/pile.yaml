# One failure situation of the affordance map, 11 blocks, under the paper's simulation protocol: an object is removed
# when its map reaches the threshold; a test succeeds if 5 are removed within 30 operations.
# `top1` and `top2` each rest across two of the four base cubes; `leaner` leans 44 deg on `post`.

name: challenging_pile
description: a 2 x 2 block bridged by two flat blocks, three blocks against it, one leaning block
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: base1, shape: box, class: green, size: [0.045, 0.045, 0.045], position: [0.4517, -0.0261], yaw_deg: 10}
  - {name: base2, shape: box, class: green, size: [0.045, 0.045, 0.045], position: [0.4439, 0.0183], yaw_deg: 10}
  - {name: base3, shape: box, class: blue, size: [0.045, 0.045, 0.045], position: [0.4961, -0.0183], yaw_deg: 10}
  - {name: base4, shape: box, class: green, size: [0.045, 0.045, 0.045], position: [0.4883, 0.0261], yaw_deg: 10}
  - {name: top1, shape: box, class: yellow, size: [0.06, 0.04, 0.03], position: [0.4739, -0.0222, 0.061], yaw_deg: 10}
  - {name: top2, shape: box, class: yellow, size: [0.06, 0.04, 0.03], position: [0.4661, 0.0222, 0.061], yaw_deg: 10}
  - {name: side1, shape: box, class: red, size: [0.05, 0.05, 0.04], position: [0.4011, -0.0122], yaw_deg: 10}
  - {name: side2, shape: box, class: green, size: [0.04, 0.05, 0.05], position: [0.4578, 0.0689], yaw_deg: 10}
  - {name: side3, shape: box, class: blue, size: [0.045, 0.04, 0.035], position: [0.4813, -0.064], yaw_deg: 10}
  - {name: post, shape: box, class: red, size: [0.045, 0.045, 0.035], position: [0.598, 0.0226], yaw_deg: 10, friction: 1.2}
  - {name: leaner, shape: box, class: yellow, size: [0.06, 0.04, 0.03], position: [0.6446, 0.0308, 0.0327], rpy_deg: [0, -44.427, -170], friction: 1.2}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-sim
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
