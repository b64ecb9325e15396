# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_06
description: 10 everyday products (2 bottles, 3 cans, 2 mugs, 2 pouches, a tray), 2 touching pairs, 1 on others
seed: 6
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: can0, shape: model, class: red, model: 'everyday:cans:170', position: [0.47259, 0.03695], yaw_deg: 49.609}
  - {name: mug1, shape: model, class: yellow, model: 'everyday:mugs:172', position: [0.5907, -0.06731], yaw_deg: 170.614}
  - {name: can2, shape: model, class: green, model: 'everyday:cans:180', position: [0.56815, 0.01335], yaw_deg: 157.568}
  - {name: pouch3, shape: model, class: yellow, model: 'everyday:pouches:183', position: [0.52925, 0.10234], yaw_deg: 99.846}
  - {name: pouch4, shape: model, class: blue, model: 'everyday:pouches:191', position: [0.45629, -0.0696], yaw_deg: -48.117}
  - {name: bottle5, shape: model, class: green, model: 'everyday:bottles:184', position: [0.53379, -0.10229], yaw_deg: 4.6}
  - {name: can6, shape: model, class: red, model: 'everyday:cans:186', position: [0.36185, 0.03745], yaw_deg: 83.853}
  - {name: bottle7, shape: model, class: green, model: 'everyday:bottles:185', position: [0.41474, 0.02877], yaw_deg: -95.623}
  - {name: mug8, shape: model, class: green, model: 'everyday:mugs:189', position: [0.44661, 0.14789], yaw_deg: 10.307}
  - {name: tray9, shape: model, class: green, model: 'everyday:trays:185', position: [0.4628, -0.07911, 0.04128], rpy_deg: [-1.742, -0.352, 162.811]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
