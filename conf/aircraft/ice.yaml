# The ICE tailless aircraft with the shipped surrogate aero database. Paper Table 1 (mass, inertia, geometry)
# comes from the schema defaults (icelab/table1.py).
# aero_db: "surrogate" or a path to a table file (docs/aero_format.md).
defaults:
  - /schema/aircraft@_here_
name: ice
