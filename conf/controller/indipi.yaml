# Baseline: the same NDI outer loop, incremental NDI rate loop with pseudo-inverse allocation [60].
# allocator: pinv (the paper's) | rpi (redistributed pseudo-inverse) | wls (weighted least squares, R and limits).
defaults:
  - /schema/controller@_here_
name: indipi
ndi:
  K1_per_s: [2.0, 2.0, 2.0]
indipi:
  K_rate_per_s: [10.0, 10.0, 10.0]
  allocator: pinv
  feedforward: false
  wls_gamma: 1.0e6
  wls_axis_weight: control_power
