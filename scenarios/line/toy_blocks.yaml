# A cell on a line (`pickcell serve`): toy blocks arrive in totes of 8, orders send them to totes A and B.

name: line_toy_blocks
description: toy blocks of four colours refilled by totes of 8, sorted by order into two totes of 16
seed: 11
tree: active_pick_and_sort   # not used by `pickcell serve`: a line runs its own tree (cell/line/tree.py)
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  camera: {width: 320, height: 240}
  bins:
    - {name: A, center: [0.42, 0.41], size: [0.24, 0.24], wall_height: 0.1}   # 9 places, two layers, beside the workspace
    - {name: B, center: [0.42, -0.41], size: [0.24, 0.24], wall_height: 0.1}
random_objects: {count: 8, shapes: [box], size: [0.04, 0.055], classes: [red, green, blue, yellow]}
sort: {red: A, green: A, blue: B, yellow: B}   # the scene's rule; each order names its own bins
policy: dqn
# a warehouse stages the next tote of what the orders need and tips it in while the arm is over a bin
supply: {set: toy_blocks, tote: 8, when: low, low: 4, draw: orders, delay: 4, max_on_table: 16, bin_capacity: 16}
