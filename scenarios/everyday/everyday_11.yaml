# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_11
description: 10 everyday products (3 bottles, a box, 3 mugs, 3 tubes), 3 touching pairs, 1 on others
seed: 11
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tube0, shape: model, class: yellow, model: 'everyday:tubes:182', position: [0.49847, -0.00756], yaw_deg: 120.889}
  - {name: bottle1, shape: model, class: red, model: 'everyday:bottles:179', position: [0.61301, -0.04822], yaw_deg: -0.988}
  - {name: mug2, shape: model, class: yellow, model: 'everyday:mugs:195', position: [0.56976, 0.02529], yaw_deg: -28.022}
  - {name: tube3, shape: model, class: yellow, model: 'everyday:tubes:195', position: [0.54115, 0.08068, 0.00143], rpy_deg: [-1.496, -0.005, 23.84]}
  - {name: bottle4, shape: model, class: yellow, model: 'everyday:bottles:171', position: [0.40193, -0.06492], yaw_deg: 156.03}
  - {name: tube5, shape: model, class: blue, model: 'everyday:tubes:180', position: [0.45629, -0.05769], yaw_deg: -92.018}
  - {name: bottle6, shape: model, class: green, model: 'everyday:bottles:196', position: [0.36606, -0.00131], yaw_deg: -25.085}
  - {name: mug7, shape: model, class: red, model: 'everyday:mugs:196', position: [0.39141, 0.07566], yaw_deg: 72.698}
  - {name: mug8, shape: model, class: red, model: 'everyday:mugs:198', position: [0.5055, -0.14313], yaw_deg: 160.4}
  - {name: box9, shape: model, class: blue, model: 'everyday:boxes:194', position: [0.53697, -0.13252, 0.09945], rpy_deg: [0.018, -0.005, 145.717]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
