# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_13
description: 10 everyday products (2 boxes, 3 cans, a pouch, 2 trays, 2 tubes), 4 touching pairs, 2 on others
seed: 13
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tray0, shape: model, class: blue, model: 'everyday:trays:185', position: [0.54801, -0.05615], yaw_deg: -1.24}
  - {name: tube1, shape: model, class: green, model: 'everyday:tubes:189', position: [0.50707, -0.0072], yaw_deg: -160.165}
  - {name: pouch2, shape: model, class: yellow, model: 'everyday:pouches:191', position: [0.42199, 0.0389], yaw_deg: -47.326}
  - {name: tube3, shape: model, class: yellow, model: 'everyday:tubes:174', position: [0.58121, 0.06806], yaw_deg: 51.78}
  - {name: tray4, shape: model, class: yellow, model: 'everyday:trays:178', position: [0.68318, -0.05973], yaw_deg: 157.403}
  - {name: box5, shape: model, class: blue, model: 'everyday:boxes:175', position: [0.69421, 0.01752], yaw_deg: -63.129}
  - {name: can6, shape: model, class: red, model: 'everyday:cans:194', position: [0.68839, 0.10708], yaw_deg: 7.583}
  - {name: can7, shape: model, class: blue, model: 'everyday:cans:195', position: [0.69935, 0.11029, 0.07008], rpy_deg: [-0.014, -0.003, -139.078]}
  - {name: can8, shape: model, class: blue, model: 'everyday:cans:181', position: [0.54976, -0.06331, 0.03219], rpy_deg: [7.519, -14.791, -52.577]}
  - {name: box9, shape: model, class: blue, model: 'everyday:boxes:172', position: [0.62397, 0.04566, 0.00098], rpy_deg: [90.011, -0.001, 43.245]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
