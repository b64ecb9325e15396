# Ten varied objects for the paper's robot experiment: a test fails after 3 failed lifts in a row on
# one object and succeeds when all 10 are lifted.  Explicit objects first, then a random drop from
# the run's seed (raised clear of what is below it, then settled).
# Thin objects side by side; `tilted` lies 41 deg on `wedge`.

name: clutter10_flat_pairs
description: touching discs, touching bars, a tile half on a step, a chip half on a stone
seed: 2
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.43], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.43], size: [0.26, 0.26]}
objects:
  - {name: disc1, shape: cylinder, class: green, size: [0.08, 0.08, 0.025], position: [0.36, 0.12]}
  - {name: disc2, shape: cylinder, class: green, size: [0.08, 0.08, 0.025], position: [0.44, 0.12]}
  - {name: bar1, shape: box, class: red, size: [0.08, 0.04, 0.03], position: [0.6, 0.14], yaw_deg: 90}
  - {name: bar2, shape: box, class: red, size: [0.08, 0.04, 0.03], position: [0.64, 0.14], yaw_deg: 90}
  - {name: step, shape: box, class: yellow, size: [0.06, 0.06, 0.035], position: [0.58, -0.13], friction: 1.2}
  - {name: tile, shape: box, class: blue, size: [0.05, 0.04, 0.025], position: [0.56, -0.13, 0.0485], friction: 1.2}
  - {name: stone, shape: box, class: blue, size: [0.05, 0.05, 0.035], position: [0.4, -0.12], yaw_deg: 40}
  - {name: chip, shape: box, class: yellow, size: [0.04, 0.04, 0.025], position: [0.41, -0.11, 0.0485], yaw_deg: 10}
random_objects: {count: 2, shapes: [box], size: [0.045, 0.07], drop_height: [0.01, 0.04], area: {center: [0.5, 0.0], size: [0.12, 0.12]}}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 60, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
