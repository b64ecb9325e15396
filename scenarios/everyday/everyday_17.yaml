# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_17
description: 10 everyday products (a bottle, 3 boxes, a mug, 3 pouches, 2 tubes), 4 touching pairs, 2 on others
seed: 17
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: box0, shape: model, class: yellow, model: 'everyday:boxes:189', position: [0.57093, 0.0299], yaw_deg: -162.283}
  - {name: mug1, shape: model, class: yellow, model: 'everyday:mugs:180', position: [0.47867, 0.03453], yaw_deg: 124.916}
  - {name: tube2, shape: model, class: green, model: 'everyday:tubes:197', position: [0.37694, 0.01853], yaw_deg: 52.701}
  - {name: pouch3, shape: model, class: red, model: 'everyday:pouches:170', position: [0.60134, -0.16466], yaw_deg: -44.599}
  - {name: bottle4, shape: model, class: blue, model: 'everyday:bottles:180', position: [0.53615, -0.08258], yaw_deg: 31.58}
  - {name: pouch5, shape: model, class: yellow, model: 'everyday:pouches:189', position: [0.44475, -0.04055], yaw_deg: -37.685}
  - {name: box6, shape: model, class: green, model: 'everyday:boxes:193', position: [0.47071, 0.14974], yaw_deg: -43.148}
  - {name: pouch7, shape: model, class: green, model: 'everyday:pouches:183', position: [0.3274, 0.08903], yaw_deg: -34.857}
  - {name: box8, shape: model, class: red, model: 'everyday:boxes:173', position: [0.44582, 0.15523, 0.06874], rpy_deg: [0.001, -0.001, -113.745]}
  - {name: tube9, shape: model, class: blue, model: 'everyday:tubes:195', position: [0.45207, -0.04432, 0.02281], rpy_deg: [0.388, -0.744, 161.318]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
