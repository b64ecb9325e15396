# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_20
description: 10 everyday products (a bottle, 2 boxes, 2 cans, 2 pouches, a tray, 2 tubes), 4 touching pairs, 2 on others
seed: 20
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: box0, shape: model, class: yellow, model: 'everyday:boxes:174', position: [0.49494, -0.0558], yaw_deg: 68.936}
  - {name: can1, shape: model, class: red, model: 'everyday:cans:182', position: [0.55376, 0.00922], yaw_deg: -37.239}
  - {name: can2, shape: model, class: red, model: 'everyday:cans:196', position: [0.47498, 0.06136], yaw_deg: 87.129}
  - {name: tube3, shape: model, class: yellow, model: 'everyday:tubes:170', position: [0.38477, 0.08075, 0.00156], rpy_deg: [-1.101, -0.008, 78.088]}
  - {name: pouch4, shape: model, class: green, model: 'everyday:pouches:171', position: [0.46931, 0.1535], yaw_deg: -99.845}
  - {name: box5, shape: model, class: yellow, model: 'everyday:boxes:172', position: [0.54652, 0.17471], yaw_deg: 137.941}
  - {name: bottle6, shape: model, class: blue, model: 'everyday:bottles:197', position: [0.39787, -0.14815], yaw_deg: -145.066}
  - {name: tray7, shape: model, class: red, model: 'everyday:trays:173', position: [0.51743, -0.15752], yaw_deg: 170.954}
  - {name: tube8, shape: model, class: red, model: 'everyday:tubes:184', position: [0.48861, -0.03125, 0.01384], rpy_deg: [-17.903, -19.665, 70.163]}
  - {name: pouch9, shape: model, class: yellow, model: 'everyday:pouches:195', position: [0.44434, 0.05176, 0.03744], rpy_deg: [12.149, 14.857, -142.322]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
