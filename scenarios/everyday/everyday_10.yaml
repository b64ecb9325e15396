# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_10
description: 10 everyday products (2 bottles, 3 boxes, 2 cans, a pouch, 2 tubes), 2 touching pairs, 1 on others
seed: 10
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: bottle0, shape: model, class: green, model: 'everyday:bottles:173', position: [0.4666, 0.01163], yaw_deg: 127.165}
  - {name: tube1, shape: model, class: green, model: 'everyday:tubes:190', position: [0.51916, 0.02889], yaw_deg: -65.859}
  - {name: box2, shape: model, class: red, model: 'everyday:boxes:197', position: [0.41985, -0.05202], yaw_deg: -48.327}
  - {name: box3, shape: model, class: yellow, model: 'everyday:boxes:170', position: [0.6045, 0.02857], yaw_deg: -61.43}
  - {name: tube4, shape: model, class: green, model: 'everyday:tubes:196', position: [0.52149, -0.12182], yaw_deg: 116.822}
  - {name: bottle5, shape: model, class: yellow, model: 'everyday:bottles:194', position: [0.3593, -0.1415], yaw_deg: -26.983}
  - {name: can6, shape: model, class: yellow, model: 'everyday:cans:191', position: [0.47084, -0.17831], yaw_deg: -150.897}
  - {name: can7, shape: model, class: yellow, model: 'everyday:cans:188', position: [0.54232, -0.19497], yaw_deg: 88.501}
  - {name: box8, shape: model, class: green, model: 'everyday:boxes:171', position: [0.41293, 0.1551], yaw_deg: -90.353}
  - {name: pouch9, shape: model, class: blue, model: 'everyday:pouches:177', position: [0.54568, 0.01821, 0.04165], rpy_deg: [0.452, 25.945, -151.642]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
