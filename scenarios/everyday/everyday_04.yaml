# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_04
description: 10 everyday products (a can, 3 mugs, 2 pouches, 2 trays, 2 tubes), 4 touching pairs, 1 on others
seed: 4
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tube0, shape: model, class: red, model: 'everyday:tubes:176', position: [0.4822, 0.0021], yaw_deg: -36.259}
  - {name: pouch1, shape: model, class: yellow, model: 'everyday:pouches:176', position: [0.59181, -0.0496], yaw_deg: -21.973}
  - {name: mug2, shape: model, class: red, model: 'everyday:mugs:190', position: [0.50558, 0.06105], yaw_deg: 0.686}
  - {name: tray3, shape: model, class: blue, model: 'everyday:trays:188', position: [0.37487, 0.06672], yaw_deg: 177.755}
  - {name: can4, shape: model, class: yellow, model: 'everyday:cans:178', position: [0.45548, 0.14129], yaw_deg: -116.428}
  - {name: mug5, shape: model, class: red, model: 'everyday:mugs:183', position: [0.53278, 0.20162], yaw_deg: -169.83}
  - {name: pouch6, shape: model, class: green, model: 'everyday:pouches:191', position: [0.40661, -0.15758], yaw_deg: -107.542}
  - {name: mug7, shape: model, class: yellow, model: 'everyday:mugs:173', position: [0.45012, -0.05444], yaw_deg: -93.66}
  - {name: tube8, shape: model, class: red, model: 'everyday:tubes:185', position: [0.60423, 0.10434], yaw_deg: 5.625}
  - {name: tray9, shape: model, class: blue, model: 'everyday:trays:194', position: [0.44552, -0.03935, 0.08484], rpy_deg: [0.003, 0.006, -169.168]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
