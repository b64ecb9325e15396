# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_15
description: 10 everyday products (a bottle, a box, a can, a mug, 2 pouches, 2 trays, 2 tubes), 2 touching pairs, 1 on others
seed: 15
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: bottle0, shape: model, class: red, model: 'everyday:bottles:193', position: [0.55533, 0.04751], yaw_deg: 93.745}
  - {name: tray1, shape: model, class: red, model: 'everyday:trays:189', position: [0.49816, 0.02341], yaw_deg: -45.265}
  - {name: pouch2, shape: model, class: red, model: 'everyday:pouches:199', position: [0.67177, -0.03467], yaw_deg: 167.676}
  - {name: tube3, shape: model, class: red, model: 'everyday:tubes:184', position: [0.56437, -0.05041], yaw_deg: -144.042}
  - {name: tray4, shape: model, class: blue, model: 'everyday:trays:199', position: [0.43667, -0.07608], yaw_deg: -9.269}
  - {name: pouch5, shape: model, class: blue, model: 'everyday:pouches:184', position: [0.33533, -0.0142], yaw_deg: -76.067}
  - {name: can6, shape: model, class: red, model: 'everyday:cans:191', position: [0.52163, 0.10914], yaw_deg: 168.603}
  - {name: mug7, shape: model, class: green, model: 'everyday:mugs:190', position: [0.39762, -0.16211], yaw_deg: -160.239}
  - {name: tube8, shape: model, class: green, model: 'everyday:tubes:196', position: [0.48873, -0.19529], yaw_deg: -164.834}
  - {name: box9, shape: model, class: yellow, model: 'everyday:boxes:185', position: [0.51549, 0.13123, 0.13361], rpy_deg: [0.011, 0.004, -175.488]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
