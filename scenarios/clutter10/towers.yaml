# Ten varied objects for the paper's robot experiment: a test fails after 3 failed lifts in a row on
# one object and succeeds when all 10 are lifted.  Explicit objects first, then a random drop from
# the run's seed (raised clear of what is below it, then settled).
# Tall, equal-height neighbours: the map sees one long top.

name: clutter10_towers
description: a row of tall blocks and a tall can, a brick and a flat block, five random drops
seed: 11
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.43], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.43], size: [0.26, 0.26]}
objects:
  - {name: tall1, shape: box, class: blue, size: [0.04, 0.04, 0.08], position: [0.42, -0.07], yaw_deg: -25}
  - {name: tall2, shape: box, class: blue, size: [0.04, 0.04, 0.08], position: [0.4563, -0.0869], yaw_deg: -25}
  - {name: tube, shape: cylinder, class: yellow, size: [0.04, 0.04, 0.08], position: [0.4925, -0.1038], yaw_deg: -25}
  - {name: brick, shape: box, class: red, size: [0.06, 0.045, 0.045], position: [0.4864, -0.0458], yaw_deg: -25}
  - {name: flat, shape: box, class: green, size: [0.07, 0.06, 0.025], position: [0.4293, -0.0026], yaw_deg: -25}
random_objects: {count: 5, shapes: [box], size: [0.045, 0.07], drop_height: [0.01, 0.04], area: {center: [0.56, 0.04], size: [0.12, 0.16]}}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 60, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
