# Models from PyBullet's example data (pybullet_data), each in its class's colour: a duck, a mug,
# a teddy bear, a Jenga block and one of the random blobs, resting on the table.

name: pybullet_models
description: a duck, a mug, a teddy bear, a Jenga block and a random blob from pybullet_data
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
objects:
  - {name: duck, shape: model, model: duck_vhacd.urdf, class: yellow, position: [0.42, -0.10], yaw_deg: 40}
  - {name: mug, shape: model, model: objects/mug.urdf, class: red, position: [0.60, -0.11]}
  - {name: teddy, shape: model, model: teddy_vhacd.urdf, class: green, position: [0.41, 0.11]}
  - {name: jenga, shape: model, model: jenga/jenga.urdf, class: blue, position: [0.55, 0.05], yaw_deg: 70}
  - {name: blob, shape: model, model: random_urdfs/123/123.urdf, class: green, position: [0.64, 0.13]}
sort: {red: left, yellow: left, green: right, blue: right}
policy: dqn
protocol: pick-and-sort
limits: {max_operations: 30, max_sim_seconds: 180}
