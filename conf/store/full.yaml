# The run store keeps every step of the time series in float64 (icelab/store/holdings.py): the default, and
# the paper's own runs (icelab paper). Not physics: left out of the run's hash and name.
defaults:
  - /schema/store@_here_
