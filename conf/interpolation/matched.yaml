# No model mismatch: plant and controller both use the cubic spline.
defaults:
  - /schema/interpolation@_here_
controller: cubic
