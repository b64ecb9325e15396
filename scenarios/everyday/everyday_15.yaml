# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_15
description: 10 everyday products (a bottle, a box, a can, a mug, 3 pouches, 3 tubes), 3 touching pairs, 2 on others
seed: 15
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: mug0, shape: model, class: yellow, model: 'everyday:mugs:188', position: [0.48446, -0.0151], yaw_deg: -12.484}
  - {name: bottle1, shape: model, class: green, model: 'everyday:bottles:190', position: [0.53362, 0.03324], yaw_deg: 151.073}
  - {name: tube2, shape: model, class: red, model: 'everyday:tubes:193', position: [0.6078, -0.08892], yaw_deg: 79.026}
  - {name: pouch3, shape: model, class: red, model: 'everyday:pouches:189', position: [0.52585, -0.08665, 0.00099], rpy_deg: [2.027, -0.14, 26.865]}
  - {name: can4, shape: model, class: red, model: 'everyday:cans:180', position: [0.42616, -0.09921], yaw_deg: -68.459}
  - {name: pouch5, shape: model, class: blue, model: 'everyday:pouches:182', position: [0.47186, 0.12141], yaw_deg: -20.959}
  - {name: tube6, shape: model, class: blue, model: 'everyday:tubes:177', position: [0.38859, 0.08359], yaw_deg: -90.273}
  - {name: box7, shape: model, class: red, model: 'everyday:boxes:180', position: [0.59884, 0.0408], yaw_deg: 156.69}
  - {name: tube8, shape: model, class: yellow, model: 'everyday:tubes:173', position: [0.49081, 0.09627, 0.03991], rpy_deg: [8.383, 0.903, 8.449]}
  - {name: pouch9, shape: model, class: green, model: 'everyday:pouches:172', position: [0.52315, -0.11206, 0.01923], rpy_deg: [3.151, 6.983, -50.345]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
