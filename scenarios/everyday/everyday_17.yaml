# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_17
description: 10 everyday products (2 bottles, 2 boxes, 2 cans, a pouch, 2 trays, a tube), 5 touching pairs, 1 on others
seed: 17
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tray0, shape: model, class: yellow, model: 'everyday:trays:188', position: [0.56668, -0.04325], yaw_deg: -123.819}
  - {name: box1, shape: model, class: yellow, model: 'everyday:boxes:173', position: [0.50419, 0.03561], yaw_deg: -53.283}
  - {name: pouch2, shape: model, class: green, model: 'everyday:pouches:188', position: [0.4483, 0.1212], yaw_deg: 19.13}
  - {name: can3, shape: model, class: green, model: 'everyday:cans:176', position: [0.38083, -0.131], yaw_deg: -59.862}
  - {name: box4, shape: model, class: green, model: 'everyday:boxes:184', position: [0.40687, -0.06336], yaw_deg: -52.545}
  - {name: bottle5, shape: model, class: green, model: 'everyday:bottles:177', position: [0.43125, 0.00281], yaw_deg: -45.915}
  - {name: can6, shape: model, class: blue, model: 'everyday:cans:191', position: [0.61078, 0.07163], yaw_deg: 155.097}
  - {name: bottle7, shape: model, class: blue, model: 'everyday:bottles:195', position: [0.49598, -0.17159], yaw_deg: 128.728}
  - {name: tube8, shape: model, class: red, model: 'everyday:tubes:184', position: [0.61659, 0.16509], yaw_deg: -43.387}
  - {name: tray9, shape: model, class: red, model: 'everyday:trays:184', position: [0.61399, -0.03383, 0.02311], rpy_deg: [-0.03, -0.052, 177.723]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
