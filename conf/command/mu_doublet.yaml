# A bank doublet: +10 deg over [5, 8) s, -10 deg over [8, 11) s, then 0, shaped (icelab/scenario/manoeuvres.py).
defaults:
  - /schema/command@_here_
kind: doublet
axis: mu
