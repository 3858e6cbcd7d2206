# Baseline: the same NDI outer loop, incremental NDI rate loop with pseudo-inverse allocation [60].
# allocator: pinv (the paper's) | rpi (redistributed pseudo-inverse) | wls (weighted least squares, R and limits).
defaults:
  - /schema/controller@_here_
name: indipi
