"""Scenarios: attitude commands and external disturbances (paper section 5)."""
