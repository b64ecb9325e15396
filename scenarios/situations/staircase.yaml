# One failure situation of the affordance map, 11 blocks, under the paper's simulation protocol: an object is removed
# when its map reaches the threshold; a test succeeds if 5 are removed within 30 operations.
# Neighbouring steps differ by 5 mm only: to a depth camera the row is one ramp.

name: challenging_staircase
description: a touching row of blue blocks rising 5 mm a step, and an L of 4.5 cm cubes
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: s1, shape: box, class: blue, size: [0.04, 0.04, 0.03], position: [0.4487, -0.1096], yaw_deg: 5}
  - {name: s2, shape: box, class: blue, size: [0.04, 0.04, 0.035], position: [0.4452, -0.0698], yaw_deg: 5}
  - {name: s3, shape: box, class: blue, size: [0.04, 0.04, 0.04], position: [0.4417, -0.0299], yaw_deg: 5}
  - {name: s4, shape: box, class: blue, size: [0.04, 0.04, 0.045], position: [0.4383, 0.0099], yaw_deg: 5}
  - {name: s5, shape: box, class: blue, size: [0.04, 0.04, 0.05], position: [0.4348, 0.0498], yaw_deg: 5}
  - {name: s6, shape: box, class: blue, size: [0.04, 0.04, 0.055], position: [0.4313, 0.0896], yaw_deg: 5}
  - {name: l1, shape: box, class: red, size: [0.045, 0.045, 0.045], position: [0.55, -0.12]}
  - {name: l2, shape: box, class: red, size: [0.045, 0.045, 0.045], position: [0.55, -0.075]}
  - {name: l3, shape: box, class: yellow, size: [0.045, 0.045, 0.045], position: [0.55, -0.03]}
  - {name: l4, shape: box, class: red, size: [0.045, 0.045, 0.045], position: [0.595, -0.12]}
  - {name: l5, shape: box, class: green, size: [0.045, 0.045, 0.045], position: [0.64, -0.12]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-sim
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
