# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_11
description: 10 everyday products (a bottle, 2 boxes, 3 cans, a mug, 2 pouches, a tube), 3 touching pairs, 1 on others
seed: 11
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: box0, shape: model, class: green, model: 'everyday:boxes:182', position: [0.60358, 0.01018], yaw_deg: 174.063}
  - {name: can1, shape: model, class: blue, model: 'everyday:cans:185', position: [0.52587, 0.02962], yaw_deg: 175.73}
  - {name: mug2, shape: model, class: green, model: 'everyday:mugs:184', position: [0.46211, 0.07525], yaw_deg: 104.485}
  - {name: pouch3, shape: model, class: red, model: 'everyday:pouches:193', position: [0.38117, 0.07281], yaw_deg: -94.844}
  - {name: bottle4, shape: model, class: red, model: 'everyday:bottles:198', position: [0.40081, -0.03083], yaw_deg: 95.871}
  - {name: pouch5, shape: model, class: red, model: 'everyday:pouches:197', position: [0.43091, -0.12677], yaw_deg: -42.136}
  - {name: can6, shape: model, class: red, model: 'everyday:cans:174', position: [0.56208, -0.07376], yaw_deg: 49.179}
  - {name: can7, shape: model, class: blue, model: 'everyday:cans:196', position: [0.54261, 0.10593, 0.0017], rpy_deg: [1.523, 0.018, 160.806]}
  - {name: box8, shape: model, class: green, model: 'everyday:boxes:176', position: [0.5036, -0.0314, 0.00097], rpy_deg: [-179.949, 66.165, -45.546]}
  - {name: tube9, shape: model, class: blue, model: 'everyday:tubes:186', position: [0.55713, 0.10268, 0.06226], rpy_deg: [1.761, 0.126, 157.024]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
