# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_09
description: 10 everyday products (3 boxes, 2 cans, 2 mugs, 2 pouches, a tube), 2 touching pairs, 2 on others
seed: 9
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: box0, shape: model, class: yellow, model: 'everyday:boxes:191', position: [0.51038, -0.03762], yaw_deg: -22.77}
  - {name: pouch1, shape: model, class: red, model: 'everyday:pouches:183', position: [0.50167, 0.04415], yaw_deg: -179.12}
  - {name: box2, shape: model, class: red, model: 'everyday:boxes:188', position: [0.42978, 0.095], yaw_deg: 11.538}
  - {name: mug3, shape: model, class: green, model: 'everyday:mugs:189', position: [0.38205, 0.02483], yaw_deg: 81.801}
  - {name: mug4, shape: model, class: yellow, model: 'everyday:mugs:196', position: [0.50065, -0.10998], yaw_deg: 156.007}
  - {name: tube5, shape: model, class: green, model: 'everyday:tubes:192', position: [0.50505, -0.17775], yaw_deg: 164.932}
  - {name: can6, shape: model, class: yellow, model: 'everyday:cans:194', position: [0.59045, -0.14312], yaw_deg: -174.835}
  - {name: can7, shape: model, class: blue, model: 'everyday:cans:176', position: [0.60885, -0.02411], yaw_deg: 65.564}
  - {name: pouch8, shape: model, class: yellow, model: 'everyday:pouches:190', position: [0.48365, -0.11466, 0.08555], rpy_deg: [-0.751, -1.279, -144.264]}
  - {name: box9, shape: model, class: blue, model: 'everyday:boxes:185', position: [0.4808, 0.03267, 0.03572], rpy_deg: [4.973, -0.972, -40.344]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
