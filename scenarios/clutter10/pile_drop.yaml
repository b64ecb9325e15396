# Ten varied objects for the paper's robot experiment: a test fails after 3 failed lifts in a row on
# one object and succeeds when all 10 are lifted.  Explicit objects first, then a random drop from
# the run's seed (raised clear of what is below it, then settled).
# The drop area is over the block, so the random objects end up covering it.

name: clutter10_pile_drop
description: a tight 2 x 3 block of equal-height objects with three random drops landing on it
seed: 5
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.43], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.43], size: [0.26, 0.26]}
objects:
  - {name: b1, shape: box, class: red, size: [0.05, 0.05, 0.05], position: [0.453, -0.0471], yaw_deg: 20}
  - {name: b2, shape: box, class: red, size: [0.05, 0.05, 0.05], position: [0.5, -0.03], yaw_deg: 20}
  - {name: b3, shape: box, class: yellow, size: [0.05, 0.05, 0.05], position: [0.547, -0.0129], yaw_deg: 20}
  - {name: c1, shape: cylinder, class: blue, size: [0.05, 0.05, 0.05], position: [0.4359, -0.0001], yaw_deg: 20}
  - {name: c2, shape: cylinder, class: blue, size: [0.05, 0.05, 0.05], position: [0.4829, 0.017], yaw_deg: 20}
  - {name: b4, shape: box, class: green, size: [0.05, 0.05, 0.05], position: [0.5299, 0.0341], yaw_deg: 20}
  - {name: loner, shape: box, class: green, size: [0.04, 0.06, 0.03], position: [0.38, 0.15]}
random_objects: {count: 3, shapes: [box], size: [0.045, 0.07], drop_height: [0.01, 0.04], area: {center: [0.5, 0.0], size: [0.1, 0.1]}}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 60, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
