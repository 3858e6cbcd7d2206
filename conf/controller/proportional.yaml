# Baseline: the ADP with its critic frozen at W0, i.e. proportional rate control (paper Remark 8).
defaults:
  - /schema/controller@_here_
name: proportional
adp:
  learn: false
