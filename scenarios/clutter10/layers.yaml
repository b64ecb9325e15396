# Ten varied objects for the paper's robot experiment: a test fails after 3 failed lifts in a row on
# one object and succeeds when all 10 are lifted.  Explicit objects first, then a random drop from
# the run's seed (raised clear of what is below it, then settled).
# The random drop covers most of the workspace, the layered group sits in its middle.

name: clutter10_layers
description: a plate half on a base block beside a kerb and a tray, six random drops around
seed: 6
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.43], size: [0.26, 0.26]}
    - {name: right, center: [0.25, -0.43], size: [0.26, 0.26]}
objects:
  - {name: base, shape: box, class: blue, size: [0.08, 0.06, 0.03], position: [0.52, 0], yaw_deg: 50}
  - {name: plate, shape: box, class: yellow, size: [0.06, 0.06, 0.025], position: [0.5329, 0.0153, 0.0435], yaw_deg: 50}
  - {name: kerb, shape: box, class: red, size: [0.08, 0.04, 0.04], position: [0.4817, 0.0321], yaw_deg: 50}
  - {name: tray, shape: box, class: green, size: [0.08, 0.06, 0.025], position: [0.4654, -0.0651], yaw_deg: 50, friction: 1.2}
random_objects: {count: 6, shapes: [box], size: [0.045, 0.07], drop_height: [0.01, 0.04], area: {center: [0.5, 0.0], size: [0.24, 0.24]}}
sort: {red: left, yellow: left, blue: right, green: right}
policy: dqn
protocol: paper-real
limits: {max_operations: 60, max_failed_lifts_same_object: 3, max_sim_seconds: 900}
