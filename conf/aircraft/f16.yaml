# @package _global_
# The F-16 of JSBSim's shipped data (NASA TP-1538): aero function trees, mass, inertia and geometry, and the
# commanded effectors' position and rate limits read from the definition's <flight_control> (issue 29;
# icelab.dynamics.jsbsim_aero). Flown by icelab's 6-DOF on the reference engine; what differs from JSBSim:
# docs/interpretation.md, "F-16". The commanded effectors and their actuator poles are the schema's
# (icelab/config.py, AircraftConfig: elevator, aileron, rudder; the definition's other surfaces held at 0).
defaults:
  - /schema/aircraft@aircraft
aircraft:
  name: f16
  jsbsim: f16
trim:
  V_fps: 700.0  # subsonic at 10,000 ft, the cross-check's point (the ICE's 1240 ft/s is supersonic there)
