# The ICE tailless aircraft, paper Table 1, with the shipped surrogate aero database.
# aero_db: "surrogate" or a path to a table file (docs/aero_format.md).
defaults:
  - /schema/aircraft@_here_
name: ice
aero_db: surrogate
weight_lbf: 32750.0
Ixx_slugft2: 35479.0
Iyy_slugft2: 78451.0
Izz_slugft2: 110627.0
Ixz_slugft2: -525.0
span_ft: 37.50
mac_ft: 28.75
S_ft2: 808.60
actuator_le_gain: 1800.0  # 18*100: unit DC gain
actuator_fast_gain: 4000.0  # 40*100: unit DC gain (the paper prints 10*100, see docs/interpretation.md)
thrust_mode: hold
autothrottle_gain_lbf_per_fps: 200.0
