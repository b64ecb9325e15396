# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_13
description: 10 everyday products (2 boxes, 3 cans, a pouch, 2 trays, 2 tubes), 2 touching pairs, 3 on others
seed: 13
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tube0, shape: model, class: green, model: 'everyday:tubes:189', position: [0.55386, -0.07235], yaw_deg: -159.05}
  - {name: tube1, shape: model, class: yellow, model: 'everyday:tubes:174', position: [0.50014, -0.00468], yaw_deg: -36.428}
  - {name: box2, shape: model, class: blue, model: 'everyday:boxes:175', position: [0.42305, 0.05065], yaw_deg: -13.706}
  - {name: can3, shape: model, class: red, model: 'everyday:cans:194', position: [0.56085, 0.04884], yaw_deg: 146.442}
  - {name: can4, shape: model, class: blue, model: 'everyday:cans:195', position: [0.64731, -0.06557], yaw_deg: -54.733}
  - {name: can5, shape: model, class: blue, model: 'everyday:cans:181', position: [0.65966, 0.02046], yaw_deg: 33.264}
  - {name: box6, shape: model, class: blue, model: 'everyday:boxes:172', position: [0.65858, 0.09762], yaw_deg: 129.732}
  - {name: tray7, shape: model, class: blue, model: 'everyday:trays:185', position: [0.57165, 0.05204, 0.06987], rpy_deg: [0.002, -0.002, -136.527]}
  - {name: pouch8, shape: model, class: yellow, model: 'everyday:pouches:191', position: [0.5534, -0.07691, 0.0332], rpy_deg: [-4.186, -0.635, -177.273]}
  - {name: tray9, shape: model, class: yellow, model: 'everyday:trays:178', position: [0.41037, 0.04851, 0.03366], rpy_deg: [-0.042, -0.066, 75.216]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
