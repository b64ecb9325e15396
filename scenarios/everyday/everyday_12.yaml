# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_12
description: 10 everyday products (a bottle, 3 boxes, a can, a mug, 3 pouches, a tube), 3 touching pairs, 1 on others
seed: 12
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: mug0, shape: model, class: yellow, model: 'everyday:mugs:178', position: [0.56391, -0.07864], yaw_deg: 22.444}
  - {name: can1, shape: model, class: red, model: 'everyday:cans:170', position: [0.52871, -0.01303], yaw_deg: 90.773}
  - {name: box2, shape: model, class: red, model: 'everyday:boxes:177', position: [0.49103, 0.06028], yaw_deg: -135.946}
  - {name: pouch3, shape: model, class: yellow, model: 'everyday:pouches:187', position: [0.32053, -0.0027], yaw_deg: -74.616}
  - {name: pouch4, shape: model, class: red, model: 'everyday:pouches:175', position: [0.36482, 0.07223], yaw_deg: -62.488}
  - {name: box5, shape: model, class: red, model: 'everyday:boxes:199', position: [0.40655, 0.16565], yaw_deg: 173.156}
  - {name: box6, shape: model, class: yellow, model: 'everyday:boxes:183', position: [0.46081, -0.05494], yaw_deg: 158.342}
  - {name: bottle7, shape: model, class: blue, model: 'everyday:bottles:186', position: [0.4229, -0.09178], yaw_deg: -132.316}
  - {name: tube8, shape: model, class: yellow, model: 'everyday:tubes:195', position: [0.58672, 0.00379], yaw_deg: -34.721}
  - {name: pouch9, shape: model, class: green, model: 'everyday:pouches:195', position: [0.53668, -0.05687, 0.10104], rpy_deg: [-0.095, 0.025, 36.108]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
