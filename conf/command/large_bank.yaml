# The paper's commands with a larger bank: mu_c = 20 sin(0.5 t) deg (alpha noise as in section 5).
defaults:
  - /schema/command@_here_
kind: paper
mu_amp_deg: 20.0
