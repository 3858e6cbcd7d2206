# Fixed-step RK4 (ode4) at 0.01 s, as in the paper; seed drives the alpha command noise.
defaults:
  - /schema/sim@_here_
dt_s: 0.01
duration_s: 50.0
seed: 0
max_rate_dps: 400.0
engine: fast  # fast: the compiled loop (icelab/fast) | reference: the readable Python loop; same time series
