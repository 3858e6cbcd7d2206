# The left elevon jumps to +10 deg at t = 10 s and jams there (a hard-over); the controllers are not told.
defaults:
  - /schema/faults@_here_
kind: stuck
position_deg: 10.0
