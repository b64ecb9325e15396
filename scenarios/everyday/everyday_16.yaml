# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_16
description: 10 everyday products (3 boxes, 2 cans, a mug, a pouch, 3 trays), 2 touching pairs, 3 on others
seed: 16
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: box0, shape: model, class: green, model: 'everyday:boxes:188', position: [0.56305, -0.0128], yaw_deg: 126.356}
  - {name: can1, shape: model, class: blue, model: 'everyday:cans:196', position: [0.50524, -0.01372], yaw_deg: -45.312}
  - {name: pouch2, shape: model, class: green, model: 'everyday:pouches:183', position: [0.55559, -0.09881, 0.00099], rpy_deg: [2.692, 0.406, -0.463]}
  - {name: tray3, shape: model, class: red, model: 'everyday:trays:187', position: [0.44989, -0.07431], yaw_deg: -22.06}
  - {name: can4, shape: model, class: blue, model: 'everyday:cans:199', position: [0.36526, -0.04115], yaw_deg: 114.308}
  - {name: mug5, shape: model, class: red, model: 'everyday:mugs:198', position: [0.53672, 0.07463], yaw_deg: 111.187}
  - {name: box6, shape: model, class: blue, model: 'everyday:boxes:173', position: [0.44029, 0.09744], yaw_deg: 136.423}
  - {name: box7, shape: model, class: yellow, model: 'everyday:boxes:178', position: [0.44907, -0.08166, 0.0247], rpy_deg: [0.001, -0.002, -81.562]}
  - {name: tray8, shape: model, class: blue, model: 'everyday:trays:189', position: [0.55348, -0.12781, 0.02379], rpy_deg: [11.666, 9.911, -38.874]}
  - {name: tray9, shape: model, class: red, model: 'everyday:trays:177', position: [0.46148, 0.07769, 0.07767], rpy_deg: [-24.777, 0.008, 111.265]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
