# A challenging clutter of 11 blocks for the paper's simulation experiment: an object is removed
# when its map reaches the threshold; a test succeeds if 5 are removed within 30 operations.
# Packed: every block touches its neighbours at the same height, so from above the clutter is one
# flat face; the map peaks on a junction until pushes split the mass.
# Turned 60 deg.

name: challenging_tee
description: a T of 4.5 cm cubes, a 2 x 5 bar and a stem
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: b1, shape: box, class: red, size: [0.045, 0.045, 0.045], position: [0.5554, -0.084], yaw_deg: 60}
  - {name: b2, shape: box, class: green, size: [0.045, 0.045, 0.045], position: [0.5165, -0.0615], yaw_deg: 60}
  - {name: b3, shape: box, class: yellow, size: [0.045, 0.045, 0.045], position: [0.4775, -0.039], yaw_deg: 60}
  - {name: b4, shape: box, class: blue, size: [0.045, 0.045, 0.045], position: [0.4385, -0.0165], yaw_deg: 60}
  - {name: b5, shape: box, class: blue, size: [0.045, 0.045, 0.045], position: [0.3996, 0.006], yaw_deg: 60}
  - {name: b6, shape: box, class: red, size: [0.045, 0.045, 0.045], position: [0.5779, -0.045], yaw_deg: 60}
  - {name: b7, shape: box, class: green, size: [0.045, 0.045, 0.045], position: [0.539, -0.0225], yaw_deg: 60}
  - {name: b8, shape: box, class: yellow, size: [0.045, 0.045, 0.045], position: [0.5, 0], yaw_deg: 60}
  - {name: b9, shape: box, class: yellow, size: [0.045, 0.045, 0.045], position: [0.461, 0.0225], yaw_deg: 60}
  - {name: b10, shape: box, class: blue, size: [0.045, 0.045, 0.045], position: [0.4221, 0.045], yaw_deg: 60}
  - {name: b11, shape: box, class: red, size: [0.045, 0.045, 0.045], position: [0.5225, 0.039], yaw_deg: 60}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-sim
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
