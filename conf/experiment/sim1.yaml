# @package _global_
# Paper Simulation 1 (section 5.1): ADP with delta_bar = 5.6, no disturbance, model mismatch
# (plant cubic, controller linear), 50 s. Compare: icelab run sim1 -m controller=adp,indipi,proportional
defaults:
  - override /controller: adp
  - override /disturbance: none
  - override /interpolation: mismatch
  - override /command: paper
experiment: sim1
controller:
  adp:
    delta_bar: 5.6
sim:
  duration_s: 50.0
