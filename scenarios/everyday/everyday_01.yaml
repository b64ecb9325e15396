# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_01
description: 10 everyday products (2 boxes, a can, a mug, 2 pouches, 3 trays, a tube), 3 touching pairs, 1 on others
seed: 1
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: pouch0, shape: model, class: yellow, model: 'everyday:pouches:182', position: [0.57651, 0.05971], yaw_deg: -45.915}
  - {name: box1, shape: model, class: blue, model: 'everyday:boxes:191', position: [0.52872, -0.02963], yaw_deg: -91.118}
  - {name: box2, shape: model, class: yellow, model: 'everyday:boxes:186', position: [0.47451, -0.09169], yaw_deg: -147.831}
  - {name: mug3, shape: model, class: green, model: 'everyday:mugs:185', position: [0.45691, 0.00701], yaw_deg: 81.374}
  - {name: tray4, shape: model, class: blue, model: 'everyday:trays:185', position: [0.51374, 0.16529], yaw_deg: -108.36}
  - {name: can5, shape: model, class: red, model: 'everyday:cans:180', position: [0.43345, 0.17752], yaw_deg: 26.374}
  - {name: tube6, shape: model, class: red, model: 'everyday:tubes:180', position: [0.38923, -0.0321], yaw_deg: 105.635}
  - {name: tray7, shape: model, class: red, model: 'everyday:trays:191', position: [0.30897, -0.04128], yaw_deg: -129.464}
  - {name: tray8, shape: model, class: blue, model: 'everyday:trays:183', position: [0.30326, 0.05327], yaw_deg: 113.216}
  - {name: pouch9, shape: model, class: red, model: 'everyday:pouches:189', position: [0.48418, -0.00307, 0.10181], rpy_deg: [1.662, -1.54, -60.916]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
