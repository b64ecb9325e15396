# A challenging clutter of 11 blocks for the paper's simulation experiment: an object is removed
# when its map reaches the threshold; a test succeeds if 5 are removed within 30 operations.
# Packed: every block touches its neighbours at the same height, so from above the clutter is one
# flat face; the map peaks on a junction until pushes split the mass.
# Turned -50 deg.

name: challenging_plus
description: a plus of 5 cm cubes, a 3 x 3 block with a cube on each of two sides
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: b1, shape: box, class: red, size: [0.05, 0.05, 0.045], position: [0.4296, 0.0062], yaw_deg: -50}
  - {name: b2, shape: box, class: green, size: [0.05, 0.05, 0.045], position: [0.4679, 0.0383], yaw_deg: -50}
  - {name: b3, shape: box, class: yellow, size: [0.05, 0.05, 0.045], position: [0.5062, 0.0704], yaw_deg: -50}
  - {name: b4, shape: box, class: blue, size: [0.05, 0.05, 0.045], position: [0.4617, -0.0321], yaw_deg: -50}
  - {name: b5, shape: box, class: blue, size: [0.05, 0.05, 0.045], position: [0.5, -0], yaw_deg: -50}
  - {name: b6, shape: box, class: red, size: [0.05, 0.05, 0.045], position: [0.5383, 0.0321], yaw_deg: -50}
  - {name: b7, shape: box, class: green, size: [0.05, 0.05, 0.045], position: [0.4938, -0.0704], yaw_deg: -50}
  - {name: b8, shape: box, class: yellow, size: [0.05, 0.05, 0.045], position: [0.5321, -0.0383], yaw_deg: -50}
  - {name: b9, shape: box, class: yellow, size: [0.05, 0.05, 0.045], position: [0.5704, -0.0062], yaw_deg: -50}
  - {name: b10, shape: box, class: blue, size: [0.05, 0.05, 0.045], position: [0.4234, -0.0643], yaw_deg: -50}
  - {name: b11, shape: box, class: red, size: [0.05, 0.05, 0.045], position: [0.5766, 0.0643], yaw_deg: -50}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-sim
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
