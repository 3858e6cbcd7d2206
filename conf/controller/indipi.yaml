# Baseline: the same NDI outer loop, incremental NDI rate loop with pseudo-inverse allocation [60].
defaults:
  - /schema/controller@_here_
name: indipi
ndi:
  K1_per_s: [2.0, 2.0, 2.0]
indipi:
  K_rate_per_s: [10.0, 10.0, 10.0]
  allocator: pinv
  feedforward: false
