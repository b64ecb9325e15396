# Ten varied objects for the paper's robot experiment: a test fails after 3 failed lifts in a row on
# one object and succeeds when all 10 are lifted.  Explicit objects first, then a random drop from
# the run's seed (raised clear of what is below it, then settled).
# Most of this scene comes from the seed: every episode is a different clutter.

name: clutter10_scatter
description: four objects spread out and six dropped over the whole middle
seed: 3
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.43], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.43], size: [0.26, 0.26]}
objects:
  - {name: slab, shape: box, class: yellow, size: [0.08, 0.08, 0.03], position: [0.5, 0]}
  - {name: crate, shape: box, class: red, size: [0.05, 0.08, 0.05], position: [0.5, 0.1]}
  - {name: puck, shape: cylinder, class: green, size: [0.07, 0.07, 0.03], position: [0.38, -0.12]}
  - {name: block, shape: box, class: blue, size: [0.04, 0.04, 0.06], position: [0.62, -0.12]}
random_objects: {count: 6, shapes: [box], size: [0.045, 0.07], drop_height: [0.01, 0.04], area: {center: [0.5, 0.0], size: [0.24, 0.24]}}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 60, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
