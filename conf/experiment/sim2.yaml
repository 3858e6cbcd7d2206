# @package _global_
# Paper Simulation 2 (section 5.2): ADP with delta_bar = 17.8 under the sinusoidal disturbance and
# the same model mismatch, 50 s. The paper's delta_bar study: icelab run sim2 -m delta_bar=5.6,17.8,56.4
defaults:
  - override /controller: adp
  - override /disturbance: sinusoidal
  - override /interpolation: mismatch
  - override /command: paper
experiment: sim2
controller:
  adp:
    delta_bar: 17.8
sim:
  duration_s: 50.0
