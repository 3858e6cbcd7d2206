# d = [0.06 sin(20t), 0.04 cos(20t), 0.03 sin(20t)] rad/s^2 on (p, q, r), Simulation 2.
defaults:
  - /schema/disturbance@_here_
kind: sinusoidal
