# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_17
description: 10 everyday products (a bottle, 3 boxes, a mug, 2 pouches, 2 trays, a tube), 4 touching pairs, 1 on others
seed: 17
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: tray0, shape: model, class: green, model: 'everyday:trays:180', position: [0.47475, -0.05776], yaw_deg: -52.895}
  - {name: box1, shape: model, class: green, model: 'everyday:boxes:171', position: [0.5738, -0.00031], yaw_deg: -169.236}
  - {name: box2, shape: model, class: blue, model: 'everyday:boxes:182', position: [0.36904, 0.01077], yaw_deg: 89.154}
  - {name: pouch3, shape: model, class: green, model: 'everyday:pouches:194', position: [0.44615, 0.05852], yaw_deg: -160.832}
  - {name: tube4, shape: model, class: red, model: 'everyday:tubes:193', position: [0.53586, 0.12136], yaw_deg: -111.073}
  - {name: bottle5, shape: model, class: green, model: 'everyday:bottles:198', position: [0.42038, -0.0929], yaw_deg: -85.165}
  - {name: pouch6, shape: model, class: green, model: 'everyday:pouches:184', position: [0.49092, -0.16585], yaw_deg: -33.362}
  - {name: mug7, shape: model, class: green, model: 'everyday:mugs:171', position: [0.61553, -0.11156], yaw_deg: 80.254}
  - {name: box8, shape: model, class: green, model: 'everyday:boxes:179', position: [0.60467, 0.0873], yaw_deg: -178.538}
  - {name: tray9, shape: model, class: green, model: 'everyday:trays:183', position: [0.53589, -0.01853, 0.09333], rpy_deg: [0.003, 0.005, 129.379]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
