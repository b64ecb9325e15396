# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_03
description: 10 everyday products (a can, 2 mugs, 3 pouches, a tray, 3 tubes), 4 touching pairs, 1 on others
seed: 3
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: pouch0, shape: model, class: red, model: 'everyday:pouches:194', position: [0.48872, 0.07106], yaw_deg: 45.596}
  - {name: tube1, shape: model, class: red, model: 'everyday:tubes:176', position: [0.46378, -0.01675, 0.00156], rpy_deg: [1.867, -0.049, -55.761]}
  - {name: mug2, shape: model, class: blue, model: 'everyday:mugs:192', position: [0.44351, -0.1114], yaw_deg: 160.604}
  - {name: can3, shape: model, class: red, model: 'everyday:cans:181', position: [0.53341, -0.0044, 0.002], rpy_deg: [-4.25, 0.006, -64.664]}
  - {name: tray4, shape: model, class: yellow, model: 'everyday:trays:195', position: [0.59187, -0.06817], yaw_deg: -116.883}
  - {name: tube5, shape: model, class: green, model: 'everyday:tubes:175', position: [0.54901, 0.17115], yaw_deg: -86.461}
  - {name: pouch6, shape: model, class: green, model: 'everyday:pouches:183', position: [0.63062, 0.13474], yaw_deg: -55.645}
  - {name: pouch7, shape: model, class: red, model: 'everyday:pouches:170', position: [0.39194, 0.0317], yaw_deg: 84.506}
  - {name: tube8, shape: model, class: red, model: 'everyday:tubes:172', position: [0.56476, -0.17415], yaw_deg: 21.424}
  - {name: mug9, shape: model, class: red, model: 'everyday:mugs:170', position: [0.47065, -0.02229, 0.0368], rpy_deg: [9.623, -25.23, 4.159]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
