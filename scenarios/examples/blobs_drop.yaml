# Six of PyBullet's random blobs (the test split, random_urdfs 850-999) dropped at random.

name: blobs_drop
description: six random_urdfs blobs of the test split dropped at random
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
random_objects: {count: 6, models: "random_urdfs:test", drop_height: [0.01, 0.03]}
sort: {default: left}
policy: dqn
protocol: pick-and-sort
limits: {max_operations: 40, max_sim_seconds: 300}
