# No model mismatch: plant and controller both use the cubic spline.
defaults:
  - /schema/interpolation@_here_
plant: cubic
controller: cubic
indipi_uses_plant_model: true
