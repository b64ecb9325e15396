# A challenging clutter of 11 blocks for the paper's simulation experiment: an object is removed
# when its map reaches the threshold; a test succeeds if 5 are removed within 30 operations.
# Packed: every block touches its neighbours at the same height, so from above the clutter is one
# flat face; the map peaks on a junction until pushes split the mass.
# Bricks lie long side along the rows; turned 25 deg.

name: challenging_bricks
description: a wall of 6 x 4 cm bricks, a row of five and a row of six, offset half a brick
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: b1, shape: box, class: red, size: [0.06, 0.04, 0.04], position: [0.3997, -0.0688], yaw_deg: 25}
  - {name: b2, shape: box, class: green, size: [0.06, 0.04, 0.04], position: [0.4541, -0.0435], yaw_deg: 25}
  - {name: b3, shape: box, class: yellow, size: [0.06, 0.04, 0.04], position: [0.5085, -0.0181], yaw_deg: 25}
  - {name: b4, shape: box, class: blue, size: [0.06, 0.04, 0.04], position: [0.5628, 0.0072], yaw_deg: 25}
  - {name: b5, shape: box, class: blue, size: [0.06, 0.04, 0.04], position: [0.6172, 0.0326], yaw_deg: 25}
  - {name: b6, shape: box, class: red, size: [0.06, 0.04, 0.04], position: [0.3556, -0.0453], yaw_deg: 25}
  - {name: b7, shape: box, class: green, size: [0.06, 0.04, 0.04], position: [0.41, -0.0199], yaw_deg: 25}
  - {name: b8, shape: box, class: yellow, size: [0.06, 0.04, 0.04], position: [0.4644, 0.0054], yaw_deg: 25}
  - {name: b9, shape: box, class: yellow, size: [0.06, 0.04, 0.04], position: [0.5187, 0.0308], yaw_deg: 25}
  - {name: b10, shape: box, class: blue, size: [0.06, 0.04, 0.04], position: [0.5731, 0.0562], yaw_deg: 25}
  - {name: b11, shape: box, class: red, size: [0.06, 0.04, 0.04], position: [0.6275, 0.0815], yaw_deg: 25}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-sim
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
