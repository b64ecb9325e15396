# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_20
description: 10 everyday products (a bottle, 2 boxes, 2 cans, 2 pouches, a tray, 2 tubes), 3 touching pairs, 2 on others
seed: 20
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: box0, shape: model, class: yellow, model: 'everyday:boxes:174', position: [0.49499, -0.05576], yaw_deg: 68.933}
  - {name: can1, shape: model, class: red, model: 'everyday:cans:182', position: [0.55376, 0.00922], yaw_deg: -37.236}
  - {name: can2, shape: model, class: red, model: 'everyday:cans:196', position: [0.47496, 0.06137], yaw_deg: 87.114}
  - {name: tube3, shape: model, class: yellow, model: 'everyday:tubes:170', position: [0.37194, 0.08333, 0.00209], rpy_deg: [-32.467, 0.073, 76.313]}
  - {name: pouch4, shape: model, class: green, model: 'everyday:pouches:171', position: [0.46938, 0.15349], yaw_deg: -99.633}
  - {name: box5, shape: model, class: yellow, model: 'everyday:boxes:172', position: [0.54656, 0.17476], yaw_deg: 138.023}
  - {name: bottle6, shape: model, class: blue, model: 'everyday:bottles:197', position: [0.59522, -0.06389], yaw_deg: -145.024}
  - {name: tube7, shape: model, class: red, model: 'everyday:tubes:184', position: [0.67948, -0.07078], yaw_deg: 75.253}
  - {name: tray8, shape: model, class: red, model: 'everyday:trays:173', position: [0.42899, 0.06448, 0.01759], rpy_deg: [-5.959, 30.785, 165.935]}
  - {name: pouch9, shape: model, class: yellow, model: 'everyday:pouches:195', position: [0.63799, -0.09505, 0.01598], rpy_deg: [-41.972, 16.612, -128.758]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
