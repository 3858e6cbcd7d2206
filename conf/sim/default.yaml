# Fixed-step RK4 (ode4) at 0.01 s, as in the paper; seed drives the alpha command noise.
# The values are the schema's (icelab/config.py, SimConfig); `icelab show-config sim1` prints them.
defaults:
  - /schema/sim@_here_
