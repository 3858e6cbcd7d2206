# An angle-of-attack doublet about trim: +2 deg over [5, 7) s, -2 deg over [7, 9) s, shaped (manoeuvres.py).
defaults:
  - /schema/command@_here_
kind: doublet
axis: alpha
amp_deg: 2.0
width_s: 2.0
