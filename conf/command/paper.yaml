# Section 5 attitude commands: alpha_c = band-limited white noise through 0.5/(5s^2+2s+0.5)
# (added to the trim alpha), mu_c = 6 sin(0.5 t) deg, beta_c = 0.
defaults:
  - /schema/command@_here_
kind: paper
