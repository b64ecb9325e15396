# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_10
description: 10 everyday products (3 boxes, a can, a mug, a pouch, a tray, 3 tubes), 3 touching pairs, 1 on others
seed: 10
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: pouch0, shape: model, class: blue, model: 'everyday:pouches:191', position: [0.55304, -0.02528], yaw_deg: 8.225}
  - {name: box1, shape: model, class: green, model: 'everyday:boxes:194', position: [0.47674, 0.03059], yaw_deg: 45.376}
  - {name: box2, shape: model, class: red, model: 'everyday:boxes:186', position: [0.41139, 0.07193], yaw_deg: -165.235}
  - {name: tube3, shape: model, class: red, model: 'everyday:tubes:182', position: [0.5919, -0.10694], yaw_deg: 21.563}
  - {name: tray4, shape: model, class: yellow, model: 'everyday:trays:187', position: [0.48452, -0.11597], yaw_deg: -179.534}
  - {name: tube5, shape: model, class: blue, model: 'everyday:tubes:171', position: [0.39494, -0.15379], yaw_deg: 166.227}
  - {name: can6, shape: model, class: red, model: 'everyday:cans:186', position: [0.53746, 0.0793], yaw_deg: 178.572}
  - {name: box7, shape: model, class: green, model: 'everyday:boxes:170', position: [0.61073, 0.12476], yaw_deg: 92.395}
  - {name: mug8, shape: model, class: red, model: 'everyday:mugs:196', position: [0.32598, 0.03379], yaw_deg: -20.101}
  - {name: tube9, shape: model, class: yellow, model: 'everyday:tubes:173', position: [0.54438, -0.02177, 0.04187], rpy_deg: [0.877, 1.151, -169.373]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
