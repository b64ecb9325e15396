# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_18
description: 10 everyday products (a bottle, 3 boxes, a can, 2 pouches, a tray, 2 tubes), 3 touching pairs, 2 on others
seed: 18
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tube0, shape: model, class: red, model: 'everyday:tubes:195', position: [0.52978, 0.01771], yaw_deg: -7.843}
  - {name: tray1, shape: model, class: blue, model: 'everyday:trays:193', position: [0.57992, -0.06751], yaw_deg: 150.598}
  - {name: pouch2, shape: model, class: red, model: 'everyday:pouches:197', position: [0.46546, -0.05821], yaw_deg: -108.089}
  - {name: bottle3, shape: model, class: blue, model: 'everyday:bottles:185', position: [0.3993, -0.04034], yaw_deg: 178.627}
  - {name: tube4, shape: model, class: red, model: 'everyday:tubes:174', position: [0.44346, 0.13544], yaw_deg: 92.737}
  - {name: box5, shape: model, class: red, model: 'everyday:boxes:197', position: [0.5308, 0.07911], yaw_deg: 173.715}
  - {name: box6, shape: model, class: red, model: 'everyday:boxes:186', position: [0.37248, 0.02394], yaw_deg: 144.011}
  - {name: can7, shape: model, class: yellow, model: 'everyday:cans:171', position: [0.64995, -0.023], yaw_deg: -85.389}
  - {name: box8, shape: model, class: red, model: 'everyday:boxes:180', position: [0.54341, -0.05205, 0.00711], rpy_deg: [0.019, 24.357, -10.772]}
  - {name: pouch9, shape: model, class: red, model: 'everyday:pouches:171', position: [0.57302, 0.09177, 0.07482], rpy_deg: [-0.142, 0.05, 62.117]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
