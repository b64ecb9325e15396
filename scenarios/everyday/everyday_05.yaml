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
  - {name: tube0, shape: model, class: green, model: 'everyday:tubes:192', position: [0.4324, -0.0085], yaw_deg: -47.806}
  - {name: tube1, shape: model, class: yellow, model: 'everyday:tubes:190', position: [0.5148, -0.03791], yaw_deg: 74.625}
  - {name: tube2, shape: model, class: red, model: 'everyday:tubes:174', position: [0.57954, -0.05076], yaw_deg: -49.823}
  - {name: bottle3, shape: model, class: blue, model: 'everyday:bottles:199', position: [0.44609, 0.05035], yaw_deg: 138.911}
  - {name: can4, shape: model, class: yellow, model: 'everyday:cans:191', position: [0.49617, 0.10984], yaw_deg: -150.451}
  - {name: tray5, shape: model, class: red, model: 'everyday:trays:188', position: [0.35436, 0.13595], yaw_deg: 41.327}
  - {name: mug6, shape: model, class: yellow, model: 'everyday:mugs:189', position: [0.3447, 0.01848], yaw_deg: 117.755}
  - {name: tube7, shape: model, class: yellow, model: 'everyday:tubes:187', position: [0.34173, -0.06836, 0.00189], rpy_deg: [3.823, -0.0, 37.906]}
  - {name: tube8, shape: model, class: blue, model: 'everyday:tubes:194', position: [0.34878, 0.03331, 0.08388], rpy_deg: [-0.044, 0.008, -177.588]}
  - {name: tube9, shape: model, class: green, model: 'everyday:tubes:186', position: [0.41485, -0.12545, 0.00222], rpy_deg: [-164.011, -0.001, -151.691]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
