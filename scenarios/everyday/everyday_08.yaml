# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_08
description: 10 everyday products (2 bottles, 2 boxes, a mug, 3 trays, 2 tubes), 2 touching pairs, 2 on others
seed: 8
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tray0, shape: model, class: yellow, model: 'everyday:trays:192', position: [0.5414, 0.0041], yaw_deg: -113.549}
  - {name: tray1, shape: model, class: red, model: 'everyday:trays:188', position: [0.41858, -0.00978], yaw_deg: 143.57}
  - {name: mug2, shape: model, class: green, model: 'everyday:mugs:196', position: [0.47588, 0.05664], yaw_deg: 155.648}
  - {name: tube3, shape: model, class: yellow, model: 'everyday:tubes:175', position: [0.46505, 0.12291], yaw_deg: 169.546}
  - {name: tube4, shape: model, class: blue, model: 'everyday:tubes:184', position: [0.44381, -0.12078], yaw_deg: 20.127}
  - {name: bottle5, shape: model, class: blue, model: 'everyday:bottles:194', position: [0.50574, -0.16192], yaw_deg: -175.881}
  - {name: bottle6, shape: model, class: green, model: 'everyday:bottles:177', position: [0.61108, -0.11963], yaw_deg: -21.681}
  - {name: box7, shape: model, class: green, model: 'everyday:boxes:184', position: [0.66855, -0.05316], yaw_deg: -167.407}
  - {name: box8, shape: model, class: red, model: 'everyday:boxes:198', position: [0.40814, 0.0028, 0.02271], rpy_deg: [-0.021, -0.015, 167.737]}
  - {name: tray9, shape: model, class: red, model: 'everyday:trays:176', position: [0.51998, -0.01473, 0.02877], rpy_deg: [-48.796, -8.26, -122.676]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
