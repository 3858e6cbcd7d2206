# NDI outer loop + critic-only ADP inner loop (paper sections 3-4), section 5 parameters.
defaults:
  - /schema/controller@_here_
name: adp
ndi:
  K1_per_s: [2.0, 2.0, 2.0]
adp:
  lam_per_s: 3.0
  R: 1.0
  Q: 5.0
  K: 500.0
  v_per_s: 1.0
  W0: [1000.0, 1000.0, 1500.0, 0.0, 0.0, 0.0, 0.0]
  W0_scale: 1.0
  delta_bar: 5.6
  k_filter_per_s: 1.0
  delta_units: deg
  learn: true
  converge_tol: 1.0
