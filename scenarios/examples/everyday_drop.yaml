# Eight everyday products drawn from the test split and dropped at random from the seed
# (`random_objects.models`): every seed gives another scene.

name: everyday_drop
description: eight products of everyday:test dropped at random
seed: 5
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
random_objects: {count: 8, models: "everyday:test", area: {size: [0.32, 0.32]}, drop_height: [0.005, 0.02]}
sort: {red: left, yellow: left, green: right, blue: right}
policy: dqn
protocol: pick-and-sort
limits: {max_operations: 60, max_sim_seconds: 600}
