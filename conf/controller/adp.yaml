# NDI outer loop + critic-only ADP inner loop (paper sections 3-4), section 5 parameters:
# the schema's defaults (icelab/config.py, ADPConfig); `icelab show-config sim1` prints them all.
defaults:
  - /schema/controller@_here_
name: adp
