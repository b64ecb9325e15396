# One failure situation of the affordance map, 11 blocks, under the paper's simulation protocol: an object is removed
# when its map reaches the threshold; a test succeeds if 5 are removed within 30 operations.
# Each `lean*` has its lower edge on the table and rests on an upper edge of `hub`.

name: challenging_leaning
description: three blocks leaning 44 deg on a central block, a touching trio and a 2 x 2 block
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: hub, shape: box, class: blue, size: [0.05, 0.05, 0.035], position: [0.54, 0.02], friction: 1.2}
  - {name: lean1, shape: box, class: red, size: [0.06, 0.045, 0.03], position: [0.4902, 0.02, 0.0327], rpy_deg: [0, -44.427, 0], friction: 1.2}
  - {name: lean2, shape: box, class: yellow, size: [0.06, 0.045, 0.03], position: [0.54, 0.0698, 0.0327], rpy_deg: [0, -44.427, -90], friction: 1.2}
  - {name: lean3, shape: box, class: green, size: [0.06, 0.045, 0.03], position: [0.54, -0.0298, 0.0327], rpy_deg: [0, -44.427, 90], friction: 1.2}
  - {name: t1, shape: box, class: red, size: [0.04, 0.04, 0.045], position: [0.36, 0.15]}
  - {name: t2, shape: box, class: red, size: [0.04, 0.04, 0.045], position: [0.4, 0.15]}
  - {name: t3, shape: box, class: yellow, size: [0.04, 0.04, 0.045], position: [0.44, 0.15]}
  - {name: q1, shape: box, class: blue, size: [0.04, 0.05, 0.04], position: [0.6252, -0.1517], yaw_deg: 30}
  - {name: q2, shape: box, class: green, size: [0.04, 0.05, 0.04], position: [0.6002, -0.1083], yaw_deg: 30}
  - {name: q3, shape: box, class: blue, size: [0.04, 0.05, 0.04], position: [0.6598, -0.1317], yaw_deg: 30}
  - {name: q4, shape: box, class: green, size: [0.04, 0.05, 0.04], position: [0.6348, -0.0883], yaw_deg: 30}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-sim
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
