# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_06
description: 10 everyday products (2 bottles, 3 cans, 2 mugs, 2 pouches, a tray), 2 touching pairs, 1 on others
seed: 6
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: can0, shape: model, class: red, model: 'everyday:cans:170', position: [0.47274, 0.03693], yaw_deg: 49.7}
  - {name: mug1, shape: model, class: yellow, model: 'everyday:mugs:172', position: [0.59067, -0.06743], yaw_deg: 170.444}
  - {name: can2, shape: model, class: green, model: 'everyday:cans:180', position: [0.56815, 0.01325], yaw_deg: 157.621}
  - {name: pouch3, shape: model, class: yellow, model: 'everyday:pouches:183', position: [0.52939, 0.10224], yaw_deg: 99.965}
  - {name: pouch4, shape: model, class: blue, model: 'everyday:pouches:191', position: [0.45856, -0.06895], yaw_deg: -50.822}
  - {name: bottle5, shape: model, class: green, model: 'everyday:bottles:184', position: [0.53351, -0.1021], yaw_deg: 3.08}
  - {name: can6, shape: model, class: red, model: 'everyday:cans:186', position: [0.36045, 0.03648, 0.00172], rpy_deg: [-1.441, -0.963, 84.297]}
  - {name: bottle7, shape: model, class: green, model: 'everyday:bottles:185', position: [0.41497, 0.02881], yaw_deg: -95.846}
  - {name: tray8, shape: model, class: green, model: 'everyday:trays:185', position: [0.44767, 0.14413], yaw_deg: 60.435}
  - {name: mug9, shape: model, class: green, model: 'everyday:mugs:189', position: [0.36349, 0.0258, 0.13347], rpy_deg: [-18.375, 6.176, 106.42]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
