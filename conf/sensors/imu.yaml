# MEMS-grade sensors (icelab/scenario/sensors.py; sources in docs/interpretation.md, Scenarios):
# gyro noise density 0.004 deg/s/sqrt(Hz) (ICM-20602 class), a residual bias of 100 deg/h (rate-grade MEMS drift,
# the turn-on offset calibrated away: imu_uncalibrated keeps it), one sample of delay,
# angular acceleration from the 2nd-order filter at 8 Hz (Butterworth, Paparazzi's INDI default),
# actuator positions through the same filter (synchronisation), 0.1 deg on mu, alpha and beta, 1 ft/s on V.
defaults:
  - /schema/sensors@_here_
kind: imu
gyro_noise_dps_rthz: 0.004
gyro_bias_dps: 0.028
delay_steps: 1
accel_filter_omega_rps: 50.27
accel_filter_zeta: 0.7071
attitude_noise_deg: 0.1
airdata_noise_deg: 0.1
airspeed_noise_fps: 1.0
