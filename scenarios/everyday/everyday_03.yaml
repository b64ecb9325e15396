# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_03
description: 10 everyday products (2 bottles, 2 boxes, 2 mugs, 2 trays, 2 tubes), 2 touching pairs, 1 on others
seed: 3
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tray0, shape: model, class: red, model: 'everyday:trays:195', position: [0.537, 0.05393], yaw_deg: 15.882}
  - {name: mug1, shape: model, class: blue, model: 'everyday:mugs:195', position: [0.4683, -0.02579], yaw_deg: 100.907}
  - {name: tube2, shape: model, class: blue, model: 'everyday:tubes:192', position: [0.50907, 0.18346], yaw_deg: -2.755}
  - {name: bottle3, shape: model, class: green, model: 'everyday:bottles:197', position: [0.41785, 0.13425], yaw_deg: -83.18}
  - {name: box4, shape: model, class: blue, model: 'everyday:boxes:173', position: [0.53321, -0.06015], yaw_deg: -106.988}
  - {name: bottle5, shape: model, class: green, model: 'everyday:bottles:194', position: [0.66057, -0.07239], yaw_deg: -96.589}
  - {name: tube6, shape: model, class: green, model: 'everyday:tubes:197', position: [0.6386, 0.05045], yaw_deg: -50.535}
  - {name: mug7, shape: model, class: blue, model: 'everyday:mugs:184', position: [0.45448, -0.12566], yaw_deg: 174.711}
  - {name: box8, shape: model, class: red, model: 'everyday:boxes:185', position: [0.51201, 0.03494, 0.01487], rpy_deg: [21.03, 43.087, 84.73]}
  - {name: tray9, shape: model, class: blue, model: 'everyday:trays:184', position: [0.58949, -0.04657, 0.00143], rpy_deg: [75.191, 0.001, 72.737]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
