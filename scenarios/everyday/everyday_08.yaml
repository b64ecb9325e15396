# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_08
description: 10 everyday products (a bottle, a box, 2 cans, a mug, a pouch, 2 trays, 2 tubes), 2 touching pairs, 2 on others
seed: 8
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: pouch0, shape: model, class: yellow, model: 'everyday:pouches:183', position: [0.48498, -0.03704], yaw_deg: -53.167}
  - {name: box1, shape: model, class: blue, model: 'everyday:boxes:181', position: [0.44855, 0.07574], yaw_deg: -107.648}
  - {name: bottle2, shape: model, class: blue, model: 'everyday:bottles:186', position: [0.5999, 0.05062], yaw_deg: -134.155}
  - {name: can3, shape: model, class: blue, model: 'everyday:cans:199', position: [0.57042, -0.01102], yaw_deg: 2.26}
  - {name: tube4, shape: model, class: green, model: 'everyday:tubes:192', position: [0.41923, -0.09836], yaw_deg: 102.472}
  - {name: tube5, shape: model, class: yellow, model: 'everyday:tubes:178', position: [0.47688, -0.16658], yaw_deg: 9.879}
  - {name: mug6, shape: model, class: red, model: 'everyday:mugs:193', position: [0.54231, 0.13911], yaw_deg: -110.69}
  - {name: can7, shape: model, class: red, model: 'everyday:cans:170', position: [0.61465, 0.16348], yaw_deg: 149.754}
  - {name: tray8, shape: model, class: green, model: 'everyday:trays:174', position: [0.48305, -0.0259, 0.0399], rpy_deg: [-0.129, -0.734, -115.179]}
  - {name: tray9, shape: model, class: red, model: 'everyday:trays:172', position: [0.57333, -0.02551, 0.10168], rpy_deg: [-0.006, 0.004, -70.608]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
