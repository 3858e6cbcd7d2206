# The left elevon is disconnected at t = 10 s and trails at zero deflection; its actuator still moves.
defaults:
  - /schema/faults@_here_
kind: floating
