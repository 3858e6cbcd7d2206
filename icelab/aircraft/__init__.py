"""The ICE aircraft: mass properties, geometry, actuators, aero model, forces and moments."""
