# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_08
description: 10 everyday products (3 cans, 3 mugs, 2 pouches, 2 trays), 2 touching pairs, 2 on others
seed: 8
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: pouch0, shape: model, class: yellow, model: 'everyday:pouches:171', position: [0.50641, -0.10336], yaw_deg: -148.283}
  - {name: mug1, shape: model, class: red, model: 'everyday:mugs:182', position: [0.47001, -0.02783], yaw_deg: 63.931}
  - {name: can2, shape: model, class: yellow, model: 'everyday:cans:196', position: [0.46168, 0.05676], yaw_deg: -122.802}
  - {name: can3, shape: model, class: red, model: 'everyday:cans:198', position: [0.57951, -0.01871], yaw_deg: 84.87}
  - {name: mug4, shape: model, class: green, model: 'everyday:mugs:190', position: [0.54539, 0.04105], yaw_deg: -126.325}
  - {name: tray5, shape: model, class: blue, model: 'everyday:trays:199', position: [0.38839, 0.13449, 0.00137], rpy_deg: [-3.816, -0.084, -123.305]}
  - {name: pouch6, shape: model, class: red, model: 'everyday:pouches:197', position: [0.33925, 0.04324], yaw_deg: 165.451}
  - {name: tray7, shape: model, class: yellow, model: 'everyday:trays:171', position: [0.57404, 0.15497], yaw_deg: -158.609}
  - {name: can8, shape: model, class: blue, model: 'everyday:cans:171', position: [0.46007, -0.0206, 0.09776], rpy_deg: [0.024, 0.011, 178.422]}
  - {name: mug9, shape: model, class: green, model: 'everyday:mugs:176', position: [0.41606, 0.11701, 0.03092], rpy_deg: [1.555, 3.708, -9.964]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
