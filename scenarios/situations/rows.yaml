# One failure situation of the affordance map, 11 blocks, under the paper's simulation protocol: an object is removed
# when its map reaches the threshold; a test succeeds if 5 are removed within 30 operations.
# Six 4 cm cubes and five flat 5 x 4.5 x 3 cm blocks, each row touching end to end.

name: challenging_rows
description: two long rows of touching blocks, about 7 mm apart
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: a1, shape: box, class: red, size: [0.04, 0.04, 0.04], position: [0.4126, -0.0985], yaw_deg: -10}
  - {name: a2, shape: box, class: yellow, size: [0.04, 0.04, 0.04], position: [0.4196, -0.0591], yaw_deg: -10}
  - {name: a3, shape: box, class: red, size: [0.04, 0.04, 0.04], position: [0.4265, -0.0197], yaw_deg: -10}
  - {name: a4, shape: box, class: yellow, size: [0.04, 0.04, 0.04], position: [0.4335, 0.0197], yaw_deg: -10}
  - {name: a5, shape: box, class: red, size: [0.04, 0.04, 0.04], position: [0.4404, 0.0591], yaw_deg: -10}
  - {name: a6, shape: box, class: yellow, size: [0.04, 0.04, 0.04], position: [0.4474, 0.0985], yaw_deg: -10}
  - {name: b1, shape: box, class: blue, size: [0.05, 0.045, 0.03], position: [0.4674, -0.0886], yaw_deg: -10}
  - {name: b2, shape: box, class: blue, size: [0.05, 0.045, 0.03], position: [0.4752, -0.0443], yaw_deg: -10}
  - {name: b3, shape: box, class: green, size: [0.05, 0.045, 0.03], position: [0.483, 0], yaw_deg: -10}
  - {name: b4, shape: box, class: blue, size: [0.05, 0.045, 0.03], position: [0.4908, 0.0443], yaw_deg: -10}
  - {name: b5, shape: box, class: blue, size: [0.05, 0.045, 0.03], position: [0.4986, 0.0886], yaw_deg: -10}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-sim
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
