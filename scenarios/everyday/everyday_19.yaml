# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_19
description: 10 everyday products (a bottle, a box, 2 cans, a mug, 2 pouches, 2 trays, a tube), 3 touching pairs, 2 on others
seed: 19
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tray0, shape: model, class: blue, model: 'everyday:trays:178', position: [0.47809, 0.03676], yaw_deg: 58.439}
  - {name: box1, shape: model, class: red, model: 'everyday:boxes:176', position: [0.53001, -0.01041], yaw_deg: -89.095}
  - {name: tray2, shape: model, class: blue, model: 'everyday:trays:189', position: [0.3342, 0.01743], yaw_deg: 138.539}
  - {name: bottle3, shape: model, class: green, model: 'everyday:bottles:194', position: [0.4029, -0.08274], yaw_deg: 71.745}
  - {name: pouch4, shape: model, class: blue, model: 'everyday:pouches:176', position: [0.48633, -0.16141], yaw_deg: -16.436}
  - {name: tube5, shape: model, class: red, model: 'everyday:tubes:170', position: [0.62372, 0.02329], yaw_deg: 18.033}
  - {name: can6, shape: model, class: green, model: 'everyday:cans:171', position: [0.59862, -0.04283], yaw_deg: -49.171}
  - {name: can7, shape: model, class: green, model: 'everyday:cans:189', position: [0.64132, -0.19704, 0.00267], rpy_deg: [-90.001, -26.643, -106.608]}
  - {name: pouch8, shape: model, class: red, model: 'everyday:pouches:183', position: [0.34582, 0.02655, 0.02016], rpy_deg: [0.875, 1.57, -93.92]}
  - {name: mug9, shape: model, class: green, model: 'everyday:mugs:172', position: [0.46118, 0.04384, 0.03606], rpy_deg: [0.034, -0.183, 165.952]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
