# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_14
description: 10 everyday products (2 bottles, a box, a can, a pouch, 2 trays, 3 tubes), 3 touching pairs, 1 on others
seed: 14
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: box0, shape: model, class: green, model: 'everyday:boxes:172', position: [0.6037, 0.02416], yaw_deg: 76.462}
  - {name: tray1, shape: model, class: yellow, model: 'everyday:trays:193', position: [0.54463, -0.02525], yaw_deg: 88.719}
  - {name: tube2, shape: model, class: yellow, model: 'everyday:tubes:190', position: [0.46199, -0.10922], yaw_deg: -171.839}
  - {name: can3, shape: model, class: blue, model: 'everyday:cans:199', position: [0.39164, -0.01964], yaw_deg: 56.491}
  - {name: tray4, shape: model, class: blue, model: 'everyday:trays:184', position: [0.45461, 0.01552], yaw_deg: -61.278}
  - {name: bottle5, shape: model, class: blue, model: 'everyday:bottles:172', position: [0.63794, -0.13837], yaw_deg: 165.544}
  - {name: bottle6, shape: model, class: yellow, model: 'everyday:bottles:183', position: [0.66559, -0.08472], yaw_deg: 97.104}
  - {name: pouch7, shape: model, class: green, model: 'everyday:pouches:198', position: [0.66589, 0.00151], yaw_deg: 90.336}
  - {name: tube8, shape: model, class: red, model: 'everyday:tubes:192', position: [0.49001, 0.09833], yaw_deg: 1.17}
  - {name: tube9, shape: model, class: red, model: 'everyday:tubes:199', position: [0.54299, -0.03666, 0.01967], rpy_deg: [1.231, 23.448, -9.39]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
