# A 2 deg angle-of-attack step on top of the trim alpha at t = 5 s, shaped (icelab/scenario/manoeuvres.py).
defaults:
  - /schema/command@_here_
kind: step
axis: alpha
amp_deg: 2.0
