# Models read from a mesh file beside the scenario: an L-shaped bracket drawn in millimetres
# (meshes/bracket.stl, an ASCII STL; scale 0.001 makes it metres), resting on its long leg, one
# lying on its other leg (rpy_deg) and one dropped from 5 cm.

name: mesh_files
description: three L-brackets from an STL file in millimetres, two resting, one dropped
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
objects:
  - {name: bracket_a, shape: model, model: meshes/bracket.stl, scale: 0.001, class: blue, position: [0.42, -0.10]}
  - {name: bracket_b, shape: model, model: meshes/bracket.stl, scale: 0.001, class: red, position: [0.58, -0.05],
     rpy_deg: [0, -90, 30]}
  - {name: bracket_c, shape: model, model: meshes/bracket.stl, scale: 0.001, class: green, position: [0.50, 0.12, 0.05]}
sort: {blue: right, default: left}
policy: dqn
protocol: pick-and-sort
limits: {max_operations: 20, max_sim_seconds: 120}
