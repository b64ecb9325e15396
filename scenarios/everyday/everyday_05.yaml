# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_05
description: 10 everyday products (a bottle, 3 cans, 2 mugs, 2 trays, 2 tubes), 2 touching pairs, 2 on others
seed: 5
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tube0, shape: model, class: blue, model: 'everyday:tubes:192', position: [0.47287, 0.00747], yaw_deg: 165.153}
  - {name: can1, shape: model, class: green, model: 'everyday:cans:181', position: [0.54439, 0.04303], yaw_deg: -113.732}
  - {name: bottle2, shape: model, class: yellow, model: 'everyday:bottles:176', position: [0.48034, 0.05246], yaw_deg: 134.051}
  - {name: mug3, shape: model, class: red, model: 'everyday:mugs:183', position: [0.42551, -0.07566], yaw_deg: 147.116}
  - {name: can4, shape: model, class: yellow, model: 'everyday:cans:176', position: [0.50501, -0.05876, 0.00199], rpy_deg: [3.848, -0.002, 104.106]}
  - {name: tube5, shape: model, class: green, model: 'everyday:tubes:182', position: [0.57052, -0.07319], yaw_deg: -91.316}
  - {name: can6, shape: model, class: yellow, model: 'everyday:cans:193', position: [0.36591, 0.0355], yaw_deg: 156.91}
  - {name: mug7, shape: model, class: red, model: 'everyday:mugs:198', position: [0.39365, 0.11439], yaw_deg: 22.548}
  - {name: tray8, shape: model, class: red, model: 'everyday:trays:194', position: [0.44385, -0.08689, 0.08515], rpy_deg: [-0.007, -0.005, -7.4]}
  - {name: tray9, shape: model, class: red, model: 'everyday:trays:178', position: [0.43454, -0.00139, 0.0553], rpy_deg: [-1.849, 43.212, -16.322]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
