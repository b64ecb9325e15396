# Ten everyday products for the robot experiment (protocol paper-real: a test fails after 3 failed
# lifts in a row at one object and succeeds when every product is in its bin).  Identities of the
# object library's everyday:test split, which nothing trains on.  Written by
# `python -m cell.scenes.everyday` (do not edit by hand: rerun it): the poses are those the
# simulator settled the clutter into, so the scene rests as written.

name: everyday_20
description: 10 everyday products (2 bottles, 2 boxes, 2 cans, 2 pouches, a tray, a tube), 2 touching pairs, 2 on others
seed: 20
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.5, 0.5]}
  bins:
    - {name: left, center: [0.25, 0.45], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.45], size: [0.26, 0.26]}
objects:
  - {name: can0, shape: model, class: green, model: 'everyday:cans:181', position: [0.50637, -0.0149], yaw_deg: 146.866}
  - {name: pouch1, shape: model, class: red, model: 'everyday:pouches:171', position: [0.56103, 0.06934], yaw_deg: 36.288}
  - {name: box2, shape: model, class: red, model: 'everyday:boxes:190', position: [0.44228, 0.07411], yaw_deg: 153.966}
  - {name: bottle3, shape: model, class: yellow, model: 'everyday:bottles:181', position: [0.34021, 0.05921], yaw_deg: -71.785}
  - {name: bottle4, shape: model, class: yellow, model: 'everyday:bottles:170', position: [0.56519, -0.04983], yaw_deg: 71.909}
  - {name: pouch5, shape: model, class: blue, model: 'everyday:pouches:178', position: [0.34322, -0.05364, 0.00097], rpy_deg: [3.95, -0.395, 124.718]}
  - {name: tube6, shape: model, class: red, model: 'everyday:tubes:187', position: [0.43053, -0.06394], yaw_deg: -96.9}
  - {name: can7, shape: model, class: yellow, model: 'everyday:cans:170', position: [0.48609, -0.08937], yaw_deg: -26.28}
  - {name: tray8, shape: model, class: green, model: 'everyday:trays:185', position: [0.40377, -0.05665, 0.02988], rpy_deg: [24.09, -21.95, -105.017]}
  - {name: box9, shape: model, class: red, model: 'everyday:boxes:170', position: [0.37668, -0.01379, 0.03796], rpy_deg: [-31.443, -7.7, 22.649]}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 80, max_failed_lifts_same_object: 3, max_sim_seconds: 1500}
