# One failure situation of the affordance map, 11 blocks, under the paper's simulation protocol: an object is removed
# when its map reaches the threshold; a test succeeds if 5 are removed within 30 operations.
# `roof` rests across the middle of the 2 x 3 pack; `leaner` leans 42 deg on `post`.

name: challenging_corner
description: eight blocks packed into one corner with a roof block, and a leaning pair in the other
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: c1, shape: box, class: yellow, size: [0.04, 0.05, 0.04], position: [0.3577, 0.0769], yaw_deg: -15}
  - {name: c2, shape: box, class: red, size: [0.04, 0.05, 0.04], position: [0.3707, 0.1252], yaw_deg: -15}
  - {name: c3, shape: box, class: yellow, size: [0.04, 0.05, 0.04], position: [0.3836, 0.1735], yaw_deg: -15}
  - {name: c4, shape: box, class: yellow, size: [0.04, 0.05, 0.04], position: [0.3964, 0.0665], yaw_deg: -15}
  - {name: c5, shape: box, class: red, size: [0.04, 0.05, 0.04], position: [0.4093, 0.1148], yaw_deg: -15}
  - {name: c6, shape: box, class: yellow, size: [0.04, 0.05, 0.04], position: [0.4223, 0.1631], yaw_deg: -15}
  - {name: roof, shape: box, class: red, size: [0.05, 0.05, 0.03], position: [0.3945, 0.1447, 0.056], yaw_deg: -15}
  - {name: c7, shape: box, class: blue, size: [0.05, 0.04, 0.035], position: [0.3272, 0.1368], yaw_deg: -15}
  - {name: post, shape: box, class: green, size: [0.05, 0.05, 0.03], position: [0.62, -0.12], yaw_deg: 35, friction: 1.2}
  - {name: leaner, shape: box, class: blue, size: [0.055, 0.04, 0.03], position: [0.5806, -0.1476, 0.0305], rpy_deg: [0, -41.8103, 35], friction: 1.2}
  - {name: next, shape: box, class: green, size: [0.04, 0.04, 0.04], position: [0.6569, -0.0942], yaw_deg: 35}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-sim
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
