# A 10 deg bank step at t = 5 s, shaped by w^2/(s^2 + 2 zeta w s + w^2) (icelab/scenario/manoeuvres.py).
defaults:
  - /schema/command@_here_
kind: step
axis: mu
