# Ten varied objects for the paper's robot experiment: a test fails after 3 failed lifts in a row on
# one object and succeeds when all 10 are lifted.  Explicit objects first, then a random drop from
# the run's seed (raised clear of what is below it, then settled).
# Round tops in contact: one wide hump in the map.

name: clutter10_cans
description: a triangle of three touching cans, a can against a crate, five random drops
seed: 4
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.43], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.43], size: [0.26, 0.26]}
objects:
  - {name: c1, shape: cylinder, class: red, size: [0.045, 0.045, 0.05], position: [0.45, -0.05]}
  - {name: c2, shape: cylinder, class: red, size: [0.045, 0.045, 0.05], position: [0.495, -0.05]}
  - {name: c3, shape: cylinder, class: yellow, size: [0.045, 0.045, 0.05], position: [0.4725, -0.011]}
  - {name: c4, shape: cylinder, class: blue, size: [0.055, 0.055, 0.065], position: [0.6, 0.12]}
  - {name: crate, shape: box, class: green, size: [0.06, 0.06, 0.05], position: [0.6, 0.0625]}
random_objects: {count: 5, shapes: [box], size: [0.045, 0.07], drop_height: [0.01, 0.04], area: {center: [0.46, 0.06], size: [0.16, 0.12]}}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 60, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
