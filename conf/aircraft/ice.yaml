# The ICE tailless aircraft with the shipped surrogate aero database. Paper Table 1 (mass, inertia, geometry)
# comes from the schema defaults (icelab/table1.py).
# aero_db: "surrogate" or a path to a table file (docs/aero_format.md).
defaults:
  - /schema/aircraft@_here_
name: ice
aero_db: surrogate
actuator_le_gain: 1800.0  # 18*100: unit DC gain
actuator_fast_gain: 4000.0  # 40*100: unit DC gain (the paper prints 10*100, see docs/interpretation.md)
thrust_mode: hold
autothrottle_gain_lbf_per_fps: 200.0
