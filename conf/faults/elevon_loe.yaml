# The left elevon keeps half its aerodynamic increment from t = 10 s (loss of effectiveness, factor 0.5).
defaults:
  - /schema/faults@_here_
kind: loe
