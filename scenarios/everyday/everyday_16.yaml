# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_16
description: 10 everyday products (a bottle, 3 boxes, a can, a mug, a pouch, a tray, 2 tubes), 2 touching pairs, 1 on others
seed: 16
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tube0, shape: model, class: blue, model: 'everyday:tubes:173', position: [0.49359, -0.01357], yaw_deg: 27.075}
  - {name: box1, shape: model, class: yellow, model: 'everyday:boxes:175', position: [0.49861, 0.04185], yaw_deg: -162.571}
  - {name: can2, shape: model, class: blue, model: 'everyday:cans:195', position: [0.4178, -0.06691], yaw_deg: -131.81}
  - {name: bottle3, shape: model, class: yellow, model: 'everyday:bottles:187', position: [0.48734, -0.09377], yaw_deg: -155.704}
  - {name: box4, shape: model, class: red, model: 'everyday:boxes:184', position: [0.53196, -0.12756], yaw_deg: -126.261}
  - {name: mug5, shape: model, class: red, model: 'everyday:mugs:187', position: [0.57932, -0.03851], yaw_deg: 178.056}
  - {name: tray6, shape: model, class: red, model: 'everyday:trays:185', position: [0.6046, 0.03498], yaw_deg: -12.128}
  - {name: tube7, shape: model, class: red, model: 'everyday:tubes:192', position: [0.4175, 0.05359], yaw_deg: -80.425}
  - {name: pouch8, shape: model, class: blue, model: 'everyday:pouches:172', position: [0.56974, 0.1173, 0.00099], rpy_deg: [1.013, 0.491, 40.903]}
  - {name: box9, shape: model, class: red, model: 'everyday:boxes:178', position: [0.59384, 0.12451, 0.03583], rpy_deg: [5.365, 3.406, 45.701]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
