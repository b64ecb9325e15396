# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_02
description: 10 everyday products (2 bottles, 3 boxes, a can, a mug, 2 pouches, a tube), 2 touching pairs, 1 on others
seed: 2
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: can0, shape: model, class: green, model: 'everyday:cans:171', position: [0.50882, -0.03528], yaw_deg: 142.681}
  - {name: tube1, shape: model, class: green, model: 'everyday:tubes:192', position: [0.54444, 0.06984], yaw_deg: -26.668}
  - {name: box2, shape: model, class: yellow, model: 'everyday:boxes:186', position: [0.54345, 0.01661], yaw_deg: -19.088}
  - {name: pouch3, shape: model, class: green, model: 'everyday:pouches:174', position: [0.44416, 0.02431], yaw_deg: 68.967}
  - {name: bottle4, shape: model, class: red, model: 'everyday:bottles:186', position: [0.65805, -0.06926], yaw_deg: -140.929}
  - {name: mug5, shape: model, class: blue, model: 'everyday:mugs:173', position: [0.63759, -0.00077], yaw_deg: 37.772}
  - {name: bottle6, shape: model, class: green, model: 'everyday:bottles:194', position: [0.32805, 0.00472], yaw_deg: -153.86}
  - {name: box7, shape: model, class: blue, model: 'everyday:boxes:170', position: [0.3711, -0.1098], yaw_deg: -40.167}
  - {name: box8, shape: model, class: yellow, model: 'everyday:boxes:198', position: [0.43249, -0.18827], yaw_deg: -148.234}
  - {name: pouch9, shape: model, class: yellow, model: 'everyday:pouches:186', position: [0.52186, -0.01435, 0.07178], rpy_deg: [0.349, -0.261, -151.452]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
