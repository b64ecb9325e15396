# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_14
description: 10 everyday products (2 bottles, a box, 2 cans, a mug, 3 trays, a tube), 3 touching pairs, 1 on others
seed: 14
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tray0, shape: model, class: red, model: 'everyday:trays:183', position: [0.52559, 0.09932], yaw_deg: -122.511}
  - {name: bottle1, shape: model, class: green, model: 'everyday:bottles:191', position: [0.53257, -0.00894], yaw_deg: 79.06}
  - {name: mug2, shape: model, class: blue, model: 'everyday:mugs:179', position: [0.54193, -0.09846], yaw_deg: 146.729}
  - {name: bottle3, shape: model, class: blue, model: 'everyday:bottles:197', position: [0.48941, -0.20876], yaw_deg: 178.445}
  - {name: box4, shape: model, class: yellow, model: 'everyday:boxes:184', position: [0.59973, -0.17085], yaw_deg: 1.615}
  - {name: can5, shape: model, class: red, model: 'everyday:cans:171', position: [0.42704, 0.13752], yaw_deg: -136.798}
  - {name: tube6, shape: model, class: green, model: 'everyday:tubes:185', position: [0.52662, 0.16604, 0.00161], rpy_deg: [1.88, 0.0, 162.333]}
  - {name: tray7, shape: model, class: green, model: 'everyday:trays:172', position: [0.64473, 0.17333], yaw_deg: 50.743}
  - {name: can8, shape: model, class: blue, model: 'everyday:cans:181', position: [0.45959, 0.01998], yaw_deg: -169.601}
  - {name: tray9, shape: model, class: yellow, model: 'everyday:trays:193', position: [0.44035, 0.0184, 0.06819], rpy_deg: [-1.418, -3.486, -41.1]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
