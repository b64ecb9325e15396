# One failure situation of the affordance map, 11 blocks, under the paper's simulation protocol: an object is removed
# when its map reaches the threshold; a test succeeds if 5 are removed within 30 operations.
# Each `span` rests across its two legs 1.4 cm apart: from above, three objects look like one.

name: challenging_bridges
description: three bridges (a flat block across two legs) and a touching pair of cubes
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: leg1a, shape: box, class: red, size: [0.04, 0.04, 0.035], position: [0.353, -0.12]}
  - {name: leg1b, shape: box, class: red, size: [0.04, 0.04, 0.035], position: [0.407, -0.12]}
  - {name: span1, shape: box, class: yellow, size: [0.06, 0.04, 0.03], position: [0.38, -0.12, 0.051]}
  - {name: leg2a, shape: box, class: blue, size: [0.04, 0.04, 0.035], position: [0.6065, -0.1234], yaw_deg: 60}
  - {name: leg2b, shape: box, class: blue, size: [0.04, 0.04, 0.035], position: [0.6335, -0.0766], yaw_deg: 60}
  - {name: span2, shape: box, class: yellow, size: [0.06, 0.04, 0.03], position: [0.62, -0.1, 0.051], yaw_deg: 60}
  - {name: leg3a, shape: box, class: green, size: [0.04, 0.04, 0.035], position: [0.3766, 0.1335], yaw_deg: -30}
  - {name: leg3b, shape: box, class: green, size: [0.04, 0.04, 0.035], position: [0.4234, 0.1065], yaw_deg: -30}
  - {name: span3, shape: box, class: yellow, size: [0.06, 0.04, 0.03], position: [0.4, 0.12, 0.051], yaw_deg: -30}
  - {name: twin1, shape: box, class: red, size: [0.05, 0.05, 0.05], position: [0.62, 0.105]}
  - {name: twin2, shape: box, class: red, size: [0.05, 0.05, 0.05], position: [0.62, 0.155]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-sim
limits: {max_operations: 30, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
