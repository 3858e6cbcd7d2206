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
  K_scaling: roll  # how K follows W0 when the bandwidth rule rescales it: roll | per_weight | none
  regressor_input: policy  # Y and Lambda from: policy (unclipped eq. 29) | applied (command sent) | position
  v_per_s: 1.0
  W0: [1000.0, 1000.0, 1500.0, 0.0, 0.0, 0.0, 0.0]
  W0_scale: 1.0
  W0_bandwidth_rps: 10.0  # > 0: W0[0:3] from this initial rate bandwidth at trim (Remark 8); <= 0: W0 as printed
  W0_convention: dimensional_per_deg  # unit of a printed W0: dimensional_per_deg | coefficient_per_rad | coefficient_per_deg
  delta_bar: 5.6
  k_filter_per_s: 1.0
  delta_units: deg
  delta_origin: trim  # delta in the cost is the deviation from trim (or zero: absolute)
  learn: true
  converge_band: 0.05
  bias_neuron: false  # ablation: a constant activation (docs/interpretation.md, Claims)
  lambda_min_every_steps: 10  # the recorded diagnostic lambda_min(P): computed every N steps, held in between
