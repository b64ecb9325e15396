# The default scene (`make demo`): a small clutter whose touching red pair is worth a push.

name: demo
description: six blocks and cylinders of three colours, two of them touching, sorted into two bins
seed: 7
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: red_a, shape: box, class: red, size: [0.05, 0.05, 0.04], position: [0.46, 0.055]}
  - {name: red_b, shape: box, class: red, size: [0.05, 0.05, 0.04], position: [0.46, 0.105]}
  - {name: blue_a, shape: cylinder, class: blue, size: [0.05, 0.05, 0.05], position: [0.58, -0.08]}
  - {name: blue_b, shape: box, class: blue, size: [0.06, 0.04, 0.045], position: [0.61, 0.09], yaw_deg: 30}
  - {name: green_a, shape: cylinder, class: green, size: [0.045, 0.045, 0.06], position: [0.4, -0.1]}
  - {name: green_b, shape: box, class: green, size: [0.045, 0.045, 0.045], position: [0.53, -0.01], yaw_deg: -20}
sort: {red: left, green: left, blue: right}
policy: dqn
protocol: pick-and-sort
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 120}
