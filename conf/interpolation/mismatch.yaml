# Paper Remark 9: the plant flies the cubic spline, the controller knows the linear interpolant.
# INDIPI gets the plant's model (Simulation 1: "INDIPI could obtain accurate model information").
defaults:
  - /schema/interpolation@_here_
