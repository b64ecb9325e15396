# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_19
description: 10 everyday products (a bottle, 2 boxes, 2 cans, 3 mugs, a pouch, a tube), 2 touching pairs, 2 on others
seed: 19
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: can0, shape: model, class: red, model: 'everyday:cans:181', position: [0.44002, 0.03821], yaw_deg: 20.61}
  - {name: tube1, shape: model, class: yellow, model: 'everyday:tubes:176', position: [0.50041, 0.01262], yaw_deg: -110.407}
  - {name: mug2, shape: model, class: yellow, model: 'everyday:mugs:171', position: [0.59016, 0.00129], yaw_deg: 166.264}
  - {name: mug3, shape: model, class: red, model: 'everyday:mugs:180', position: [0.45077, -0.08694], yaw_deg: -52.007}
  - {name: bottle4, shape: model, class: blue, model: 'everyday:bottles:198', position: [0.51777, -0.07276], yaw_deg: 84.75}
  - {name: can5, shape: model, class: green, model: 'everyday:cans:176', position: [0.53154, 0.1107], yaw_deg: -55.452}
  - {name: mug6, shape: model, class: blue, model: 'everyday:mugs:183', position: [0.36699, 0.00095], yaw_deg: 120.422}
  - {name: pouch7, shape: model, class: yellow, model: 'everyday:pouches:196', position: [0.56626, 0.00416, 0.08552], rpy_deg: [2.552, 3.032, 33.319]}
  - {name: box8, shape: model, class: red, model: 'everyday:boxes:183', position: [0.50584, -0.0707, 0.11495], rpy_deg: [0.077, -2.66, -17.858]}
  - {name: box9, shape: model, class: green, model: 'everyday:boxes:175', position: [0.63144, 0.15113, 0.00099], rpy_deg: [-89.997, -0.0, -62.531]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
