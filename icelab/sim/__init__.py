"""Equations of motion, the plant, trim and the one simulation loop."""
