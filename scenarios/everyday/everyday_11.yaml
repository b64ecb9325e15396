# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_11
description: 10 everyday products (3 bottles, a box, 3 mugs, 3 tubes), 3 touching pairs, 1 on others
seed: 11
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tube0, shape: model, class: yellow, model: 'everyday:tubes:182', position: [0.49858, -0.00747], yaw_deg: 121.045}
  - {name: bottle1, shape: model, class: red, model: 'everyday:bottles:179', position: [0.61301, -0.04823], yaw_deg: -0.984}
  - {name: mug2, shape: model, class: yellow, model: 'everyday:mugs:195', position: [0.56979, 0.02536], yaw_deg: -28.089}
  - {name: tube3, shape: model, class: yellow, model: 'everyday:tubes:195', position: [0.54123, 0.08076, 0.00143], rpy_deg: [-1.534, -0.011, 23.784]}
  - {name: bottle4, shape: model, class: yellow, model: 'everyday:bottles:171', position: [0.40188, -0.06492], yaw_deg: 156.033}
  - {name: tube5, shape: model, class: blue, model: 'everyday:tubes:180', position: [0.45625, -0.05768], yaw_deg: -92.074}
  - {name: bottle6, shape: model, class: green, model: 'everyday:bottles:196', position: [0.36606, -0.00133], yaw_deg: -25.104}
  - {name: mug7, shape: model, class: red, model: 'everyday:mugs:196', position: [0.39138, 0.07564], yaw_deg: 72.701}
  - {name: mug8, shape: model, class: red, model: 'everyday:mugs:198', position: [0.5055, -0.14313], yaw_deg: 160.4}
  - {name: box9, shape: model, class: blue, model: 'everyday:boxes:194', position: [0.47393, -0.04922, 0.042], rpy_deg: [-4.5, 0.114, 121.689]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
