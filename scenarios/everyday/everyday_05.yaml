# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_05
description: 10 everyday products (a bottle, a can, a mug, a tray, 6 tubes), 2 touching pairs, 1 on others
seed: 5
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tube0, shape: model, class: green, model: 'everyday:tubes:192', position: [0.43195, -0.00828], yaw_deg: -48.067}
  - {name: tube1, shape: model, class: yellow, model: 'everyday:tubes:190', position: [0.51422, -0.03804], yaw_deg: 74.327}
  - {name: tube2, shape: model, class: red, model: 'everyday:tubes:174', position: [0.57537, -0.05641, 0.00217], rpy_deg: [26.458, 0.0, -56.158]}
  - {name: bottle3, shape: model, class: blue, model: 'everyday:bottles:199', position: [0.44611, 0.05028], yaw_deg: 138.881}
  - {name: can4, shape: model, class: yellow, model: 'everyday:cans:191', position: [0.49613, 0.10982], yaw_deg: -150.47}
  - {name: tray5, shape: model, class: red, model: 'everyday:trays:188', position: [0.35436, 0.13595], yaw_deg: 41.326}
  - {name: mug6, shape: model, class: yellow, model: 'everyday:mugs:189', position: [0.34471, 0.01844], yaw_deg: 117.7}
  - {name: tube7, shape: model, class: yellow, model: 'everyday:tubes:187', position: [0.34105, -0.06704], yaw_deg: 36.467}
  - {name: tube8, shape: model, class: blue, model: 'everyday:tubes:194', position: [0.49955, 0.12758, 0.13418], rpy_deg: [0.006, -0.001, -177.625]}
  - {name: tube9, shape: model, class: green, model: 'everyday:tubes:186', position: [0.54974, -0.17891, 0.00168], rpy_deg: [136.822, 0.006, 164.08]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
