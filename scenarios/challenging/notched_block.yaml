# A challenging clutter of 11 blocks for the paper's simulation experiment: an object is removed
# when its map reaches the threshold; a test succeeds if 5 are removed within 30 operations.
# Packed: every block touches its neighbours at the same height, so from above the clutter is one
# flat face; the map peaks on a junction until pushes split the mass.
# Turned -35 deg.

name: challenging_notched_block
description: a 4 x 3 block of 4.5 cm cubes, one corner missing
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: b1, shape: box, class: red, size: [0.045, 0.045, 0.045], position: [0.4447, 0.0387], yaw_deg: -35}
  - {name: b2, shape: box, class: green, size: [0.045, 0.045, 0.045], position: [0.4705, 0.0756], yaw_deg: -35}
  - {name: b3, shape: box, class: yellow, size: [0.045, 0.045, 0.045], position: [0.4558, -0.024], yaw_deg: -35}
  - {name: b4, shape: box, class: blue, size: [0.045, 0.045, 0.045], position: [0.4816, 0.0129], yaw_deg: -35}
  - {name: b5, shape: box, class: blue, size: [0.045, 0.045, 0.045], position: [0.5074, 0.0498], yaw_deg: -35}
  - {name: b6, shape: box, class: red, size: [0.045, 0.045, 0.045], position: [0.4926, -0.0498], yaw_deg: -35}
  - {name: b7, shape: box, class: green, size: [0.045, 0.045, 0.045], position: [0.5184, -0.0129], yaw_deg: -35}
  - {name: b8, shape: box, class: yellow, size: [0.045, 0.045, 0.045], position: [0.5442, 0.024], yaw_deg: -35}
  - {name: b9, shape: box, class: yellow, size: [0.045, 0.045, 0.045], position: [0.5295, -0.0756], yaw_deg: -35}
  - {name: b10, shape: box, class: blue, size: [0.045, 0.045, 0.045], position: [0.5553, -0.0387], yaw_deg: -35}
  - {name: b11, shape: box, class: red, size: [0.045, 0.045, 0.045], position: [0.5811, -0.0019], yaw_deg: -35}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-sim
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
