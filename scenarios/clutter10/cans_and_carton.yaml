# Ten varied objects for the paper's robot experiment: a test fails after 3 failed lifts in a row on
# one object and succeeds when all 10 are lifted.  Explicit objects first, then a random drop from
# the run's seed (raised clear of what is below it, then settled).
# The explicit half is on the robot's side (x < 0.5), the drop on the far half.

name: clutter10_cans_and_carton
description: two touching cans, a carton with a lid half on it, a flat tin, and four random drops
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.43], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.43], size: [0.26, 0.26]}
objects:
  - {name: can1, shape: cylinder, class: red, size: [0.06, 0.06, 0.07], position: [0.42, 0.1]}
  - {name: can2, shape: cylinder, class: red, size: [0.05, 0.05, 0.07], position: [0.42, 0.155]}
  - {name: carton, shape: box, class: green, size: [0.08, 0.05, 0.04], position: [0.4, -0.02], yaw_deg: 15}
  - {name: tin, shape: cylinder, class: yellow, size: [0.07, 0.07, 0.035], position: [0.4, -0.13]}
  - {name: brick, shape: box, class: blue, size: [0.05, 0.04, 0.03], position: [0.475, -0.055], yaw_deg: 15}
  - {name: lid, shape: box, class: blue, size: [0.06, 0.04, 0.025], position: [0.41, -0.005, 0.0535], yaw_deg: 15}
random_objects: {count: 4, shapes: [box], size: [0.045, 0.07], drop_height: [0.01, 0.04], area: {center: [0.56, 0.0], size: [0.12, 0.24]}}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 60, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
