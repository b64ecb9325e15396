# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_07
description: 10 everyday products (a bottle, 2 boxes, 2 mugs, 4 pouches, a tray), 4 touching pairs, 1 on others
seed: 7
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: pouch0, shape: model, class: red, model: 'everyday:pouches:182', position: [0.5629, 0.05857], yaw_deg: 16.097}
  - {name: pouch1, shape: model, class: red, model: 'everyday:pouches:197', position: [0.50502, -0.04366], yaw_deg: 137.374}
  - {name: tray2, shape: model, class: blue, model: 'everyday:trays:195', position: [0.46078, -0.11842], yaw_deg: 133.327}
  - {name: mug3, shape: model, class: red, model: 'everyday:mugs:176', position: [0.42829, 0.05063], yaw_deg: 54.786}
  - {name: mug4, shape: model, class: green, model: 'everyday:mugs:172', position: [0.31402, 0.07273], yaw_deg: 159.2}
  - {name: pouch5, shape: model, class: blue, model: 'everyday:pouches:173', position: [0.32737, -0.03273], yaw_deg: 142.435}
  - {name: box6, shape: model, class: green, model: 'everyday:boxes:172', position: [0.37001, -0.12638], yaw_deg: -25.158}
  - {name: pouch7, shape: model, class: blue, model: 'everyday:pouches:198', position: [0.63776, -0.04742], yaw_deg: 32.807}
  - {name: bottle8, shape: model, class: red, model: 'everyday:bottles:170', position: [0.55034, 0.14973], yaw_deg: -100.826}
  - {name: box9, shape: model, class: blue, model: 'everyday:boxes:190', position: [0.54777, 0.05082, 0.03953], rpy_deg: [-0.977, -0.113, 75.455]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
