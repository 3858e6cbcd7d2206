# MEMS-grade sensors (icelab/scenario/sensors.py; sources in docs/interpretation.md, Scenarios):
# imu with the gyro's zero-rate offset left in: 1 deg/s (ICM-20602 datasheet, typical), not calibrated away;
# gyro noise density 0.004 deg/s/sqrt(Hz), one sample of delay,
# angular acceleration from the 2nd-order filter at 8 Hz (Butterworth, Paparazzi's INDI default),
# actuator positions through the same filter (synchronisation), 0.1 deg on mu, alpha and beta, 1 ft/s on V.
defaults:
  - /schema/sensors@_here_
kind: imu
gyro_noise_dps_rthz: 0.004
gyro_bias_dps: 1.0
delay_steps: 1
accel_filter_omega_rps: 50.27
accel_filter_zeta: 0.7071
attitude_noise_deg: 0.1
airdata_noise_deg: 0.1
airspeed_noise_fps: 1.0
