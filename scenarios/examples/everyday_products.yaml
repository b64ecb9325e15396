# Procedural everyday products of the object library's test split (robots/objects/everyday.py),
# placed by hand: a standing bottle, a mug, a can, a carton, a tray, a pouch and a tube.

name: everyday_products
description: seven everyday products of the test split, one of each family, resting on the table
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
objects:
  - {name: bottle, shape: model, model: "everyday:bottles:170", class: green, position: [0.38, -0.14]}
  - {name: mug, shape: model, model: "everyday:mugs:171", class: red, position: [0.40, 0.02], yaw_deg: 90}
  - {name: can, shape: model, model: "everyday:cans:170", class: blue, position: [0.39, 0.15]}
  - {name: carton, shape: model, model: "everyday:boxes:172", class: yellow, position: [0.53, -0.12], yaw_deg: 20}
  - {name: tray, shape: model, model: "everyday:trays:171", class: blue, position: [0.53, 0.06], yaw_deg: 90}
  - {name: pouch, shape: model, model: "everyday:pouches:170", class: green, position: [0.65, -0.03], yaw_deg: 90}
  - {name: tube, shape: model, model: "everyday:tubes:170", class: red, position: [0.66, 0.16]}
sort: {red: left, yellow: left, green: right, blue: right}
policy: dqn
protocol: pick-and-sort
limits: {max_operations: 40, max_sim_seconds: 240}
