# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_02
description: 10 everyday products (2 bottles, 3 boxes, 3 cans, a mug, a tube), 3 touching pairs, 2 on others
seed: 2
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: can0, shape: model, class: green, model: 'everyday:cans:180', position: [0.58723, 0.11852], yaw_deg: 13.501}
  - {name: can1, shape: model, class: green, model: 'everyday:cans:177', position: [0.53045, 0.03217], yaw_deg: -79.855}
  - {name: tube2, shape: model, class: blue, model: 'everyday:tubes:174', position: [0.4993, -0.05882], yaw_deg: -67.148}
  - {name: bottle3, shape: model, class: blue, model: 'everyday:bottles:185', position: [0.64601, 0.07365], yaw_deg: 63.698}
  - {name: can4, shape: model, class: red, model: 'everyday:cans:185', position: [0.62634, 0.0136], yaw_deg: 83.765}
  - {name: box5, shape: model, class: yellow, model: 'everyday:boxes:193', position: [0.59946, -0.09474], yaw_deg: -73.965}
  - {name: bottle6, shape: model, class: red, model: 'everyday:bottles:180', position: [0.36826, 0.02], yaw_deg: -55.83}
  - {name: box7, shape: model, class: red, model: 'everyday:boxes:175', position: [0.45465, -0.00031], yaw_deg: 64.366}
  - {name: mug8, shape: model, class: red, model: 'everyday:mugs:175', position: [0.57036, 0.11142, 0.06934], rpy_deg: [-6.355, 6.293, 1.533]}
  - {name: box9, shape: model, class: yellow, model: 'everyday:boxes:172', position: [0.5436, 0.00706, 0.08032], rpy_deg: [2.139, -3.829, 160.883]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
