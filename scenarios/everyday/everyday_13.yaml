# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_13
description: 10 everyday products (2 boxes, 3 cans, a pouch, 2 trays, 2 tubes), 2 touching pairs, 3 on others
seed: 13
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tray0, shape: model, class: blue, model: 'everyday:trays:185', position: [0.54845, -0.05733], yaw_deg: -1.511}
  - {name: tube1, shape: model, class: green, model: 'everyday:tubes:189', position: [0.50705, -0.00723], yaw_deg: -159.667}
  - {name: pouch2, shape: model, class: yellow, model: 'everyday:pouches:191', position: [0.42241, 0.03885], yaw_deg: -47.111}
  - {name: tube3, shape: model, class: yellow, model: 'everyday:tubes:174', position: [0.58106, 0.06817], yaw_deg: 51.763}
  - {name: can4, shape: model, class: red, model: 'everyday:cans:194', position: [0.66966, -0.06505], yaw_deg: 7.664}
  - {name: can5, shape: model, class: blue, model: 'everyday:cans:195', position: [0.68369, 0.02096], yaw_deg: -54.669}
  - {name: can6, shape: model, class: blue, model: 'everyday:cans:181', position: [0.67802, 0.10435, 0.00179], rpy_deg: [-2.357, 0.004, 31.381]}
  - {name: tray7, shape: model, class: yellow, model: 'everyday:trays:178', position: [0.59624, 0.06871, 0.02484], rpy_deg: [13.259, -7.651, 81.307]}
  - {name: box8, shape: model, class: blue, model: 'everyday:boxes:175', position: [0.55905, -0.06869, 0.04015], rpy_deg: [0.013, -0.0, -149.003]}
  - {name: box9, shape: model, class: blue, model: 'everyday:boxes:172', position: [0.44734, 0.03237, 0.03782], rpy_deg: [4.509, 3.595, 44.523]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
