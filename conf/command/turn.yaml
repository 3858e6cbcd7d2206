# A level coordinated turn: bank to 30 deg from t = 5 s, beta_c = 0, alpha_c raised for the load factor
# 1/cos(mu_c) with linear lift (zero-lift alpha from the plant's CL slope at trim unless given).
defaults:
  - /schema/command@_here_
kind: turn
amp_deg: 30.0
shape_omega_rps: 1.0
