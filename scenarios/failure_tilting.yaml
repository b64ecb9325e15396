# Failure case 3 of the paper: an over-tilted object.
# `tilted` lies on the -x slope of `wedge` (atan(0.03 / 0.035) = 40.6 deg), its lower edge on the
# table; friction 1.2 on both keeps it there.

name: failure_tilting
description: "a green box lying on the 41 degree slope of a yellow wedge: the map's lift point is on a tilted face"
seed: 0
tree: active_pick_and_sort
cell:
  workspace: {center: [0.5, 0.0], size: [0.45, 0.45]}
  bins:
    - {name: left, center: [0.25, 0.42], size: [0.18, 0.18]}
    - {name: right, center: [0.25, -0.42], size: [0.18, 0.18]}
objects:
  - {name: wedge, shape: prism, class: yellow, size: [0.07, 0.06, 0.03], position: [0.52, 0], friction: 1.2}
  - {name: tilted, shape: box, class: green, size: [0.045, 0.04, 0.025], position: [0.4939, 0, 0.0251], rpy_deg: [0, -40.6013, 0], friction: 1.2}
sort: {green: left, yellow: right}
policy: dqn
protocol: pick-and-sort
