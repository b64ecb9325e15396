# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_09
description: 10 everyday products (2 bottles, 2 boxes, a mug, 2 pouches, 3 trays), 2 touching pairs, 1 on others
seed: 9
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: mug0, shape: model, class: green, model: 'everyday:mugs:183', position: [0.43416, 0.06943], yaw_deg: 173.425}
  - {name: bottle1, shape: model, class: yellow, model: 'everyday:bottles:186', position: [0.46657, 0.00455], yaw_deg: -43.116}
  - {name: box2, shape: model, class: blue, model: 'everyday:boxes:197', position: [0.52744, -0.05601], yaw_deg: -166.603}
  - {name: tray3, shape: model, class: yellow, model: 'everyday:trays:193', position: [0.65792, 0.07052], yaw_deg: -42.793}
  - {name: bottle4, shape: model, class: yellow, model: 'everyday:bottles:174', position: [0.57123, 0.11991], yaw_deg: 22.423}
  - {name: tray5, shape: model, class: yellow, model: 'everyday:trays:195', position: [0.50505, 0.15406], yaw_deg: -94.661}
  - {name: pouch6, shape: model, class: red, model: 'everyday:pouches:177', position: [0.41942, -0.14447], yaw_deg: -74.083}
  - {name: tray7, shape: model, class: yellow, model: 'everyday:trays:170', position: [0.54214, -0.14535], yaw_deg: -176.914}
  - {name: pouch8, shape: model, class: yellow, model: 'everyday:pouches:197', position: [0.6409, 0.15827, 0.00099], rpy_deg: [22.078, 7.619, 122.119]}
  - {name: box9, shape: model, class: red, model: 'everyday:boxes:173', position: [0.39645, -0.12729, 0.02639], rpy_deg: [2.106, 3.681, -155.912]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
