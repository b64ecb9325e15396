# Ten varied objects for the paper's robot experiment: a test fails after 3 failed lifts in a row on
# one object and succeeds when all 10 are lifted.  Explicit objects first, then a random drop from
# the run's seed (raised clear of what is below it, then settled).
# Ridges give the map many narrow peaks close together.

name: clutter10_bricks
description: three touching bricks in a row, the middle one taller, a can against a cube, five random drops
seed: 8
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.43], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.43], size: [0.26, 0.26]}
objects:
  - {name: b1, shape: box, class: red, size: [0.05, 0.07, 0.04], position: [0.4, 0.06]}
  - {name: b2, shape: box, class: yellow, size: [0.05, 0.07, 0.045], position: [0.45, 0.06]}
  - {name: b3, shape: box, class: red, size: [0.05, 0.07, 0.04], position: [0.5, 0.06]}
  - {name: can, shape: cylinder, class: blue, size: [0.06, 0.06, 0.06], position: [0.62, -0.14]}
  - {name: cube, shape: box, class: green, size: [0.05, 0.05, 0.05], position: [0.62, -0.085]}
random_objects: {count: 5, shapes: [box], size: [0.045, 0.07], drop_height: [0.01, 0.04], area: {center: [0.55, 0.0], size: [0.14, 0.24]}}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 60, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
