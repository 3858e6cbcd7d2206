# The left elevon jams where it is at t = 10 s (icelab/scenario/faults.py); the controllers are not told.
defaults:
  - /schema/faults@_here_
kind: stuck
