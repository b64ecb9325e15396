# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_12
description: 10 everyday products (a bottle, 3 boxes, a can, a mug, 3 pouches, a tube), 4 touching pairs, 1 on others
seed: 12
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: mug0, shape: model, class: yellow, model: 'everyday:mugs:178', position: [0.56388, -0.07872], yaw_deg: 22.689}
  - {name: can1, shape: model, class: red, model: 'everyday:cans:170', position: [0.52757, -0.01359], yaw_deg: 91.766}
  - {name: box2, shape: model, class: red, model: 'everyday:boxes:177', position: [0.48982, 0.05971], yaw_deg: -136.071}
  - {name: pouch3, shape: model, class: yellow, model: 'everyday:pouches:187', position: [0.32053, -0.0027], yaw_deg: -74.137}
  - {name: pouch4, shape: model, class: red, model: 'everyday:pouches:175', position: [0.36448, 0.07226], yaw_deg: -62.782}
  - {name: box5, shape: model, class: red, model: 'everyday:boxes:199', position: [0.40652, 0.16565], yaw_deg: 173.128}
  - {name: box6, shape: model, class: yellow, model: 'everyday:boxes:183', position: [0.46231, -0.10201], yaw_deg: 158.932}
  - {name: pouch7, shape: model, class: green, model: 'everyday:pouches:195', position: [0.38206, -0.16986], yaw_deg: -109.831}
  - {name: bottle8, shape: model, class: blue, model: 'everyday:bottles:186', position: [0.58662, 0.00392], yaw_deg: -7.293}
  - {name: tube9, shape: model, class: yellow, model: 'everyday:tubes:195', position: [0.53662, -0.05705, 0.10141], rpy_deg: [0.018, -0.026, -11.08]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
