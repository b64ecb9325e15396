# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_10
description: 10 everyday products (a bottle, 2 boxes, 2 cans, 2 mugs, 2 trays, a tube), 3 touching pairs, 2 on others
seed: 10
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: box0, shape: model, class: green, model: 'everyday:boxes:181', position: [0.61055, 0.05092], yaw_deg: 68.86}
  - {name: tube1, shape: model, class: blue, model: 'everyday:tubes:177', position: [0.50088, -0.00138], yaw_deg: 15.887}
  - {name: mug2, shape: model, class: yellow, model: 'everyday:mugs:177', position: [0.41449, -0.0318], yaw_deg: 166.609}
  - {name: tray3, shape: model, class: green, model: 'everyday:trays:187', position: [0.45659, 0.20106], yaw_deg: 178.376}
  - {name: mug4, shape: model, class: red, model: 'everyday:mugs:178', position: [0.4796, 0.12284], yaw_deg: -59.839}
  - {name: bottle5, shape: model, class: red, model: 'everyday:bottles:170', position: [0.47464, 0.04285], yaw_deg: 21.531}
  - {name: can6, shape: model, class: blue, model: 'everyday:cans:180', position: [0.52012, -0.05663], yaw_deg: 131.818}
  - {name: tray7, shape: model, class: blue, model: 'everyday:trays:199', position: [0.59997, 0.05472, 0.03705], rpy_deg: [0.01, 0.007, 54.813]}
  - {name: box8, shape: model, class: green, model: 'everyday:boxes:198', position: [0.41526, 0.03575, 0.00098], rpy_deg: [-90.012, -0.006, 121.427]}
  - {name: can9, shape: model, class: blue, model: 'everyday:cans:185', position: [0.47058, 0.1234, 0.10158], rpy_deg: [-0.005, -0.007, -97.787]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
