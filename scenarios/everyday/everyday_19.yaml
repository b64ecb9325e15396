# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_19
description: 10 everyday products (3 boxes, a can, a mug, 3 trays, 2 tubes), 2 touching pairs, 3 on others
seed: 19
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tray0, shape: model, class: red, model: 'everyday:trays:172', position: [0.52434, -0.02832], yaw_deg: 10.785}
  - {name: box1, shape: model, class: green, model: 'everyday:boxes:189', position: [0.49219, 0.06386], yaw_deg: -99.987}
  - {name: tube2, shape: model, class: blue, model: 'everyday:tubes:178', position: [0.4108, 0.08289], yaw_deg: -126.19}
  - {name: tube3, shape: model, class: green, model: 'everyday:tubes:199', position: [0.40871, -0.04141], yaw_deg: 45.938}
  - {name: box4, shape: model, class: blue, model: 'everyday:boxes:197', position: [0.36372, -0.12032], yaw_deg: 140.668}
  - {name: mug5, shape: model, class: blue, model: 'everyday:mugs:173', position: [0.64866, -0.00292], yaw_deg: 68.095}
  - {name: can6, shape: model, class: blue, model: 'everyday:cans:196', position: [0.61387, -0.08209, 0.00172], rpy_deg: [1.823, 0.03, -58.525]}
  - {name: box7, shape: model, class: yellow, model: 'everyday:boxes:187', position: [0.43794, -0.05055, 0.04302], rpy_deg: [-0.797, -0.825, -179.852]}
  - {name: tray8, shape: model, class: green, model: 'everyday:trays:196', position: [0.5418, -0.027, 0.04361], rpy_deg: [0.01, -0.019, 78.854]}
  - {name: tray9, shape: model, class: yellow, model: 'everyday:trays:198', position: [0.48304, 0.08847, 0.03115], rpy_deg: [-0.787, -2.236, -173.528]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
