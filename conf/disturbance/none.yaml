# No external disturbance (Simulation 1).
defaults:
  - /schema/disturbance@_here_
kind: none
