# Thesis chapter 4, experiment 5: the graduated rotary plate turns the IMU 90 deg in yaw.
# Table 4.1 reports the yaw error of IKZ and HIKZ (unit not stated; read as radians). The text
# says IKZ measured 70 deg and HIKZ 84 deg of a 90 deg turn.
schema_version: 1
name: exp5_yaw_plus
description: "thesis experiment 5 (Yaw+): rotary plate, 90 deg"
site: {name: Mexicali, latitude_deg: 32.62, longitude_deg: -115.45, height_m: 0, date: 2026-06-01}
tables:
  rotary: {}
mount: {on: rotary}
imu: {accel_range_g: 4, gyro_range_dps: 500, dlpf_config: 1, rate_hz: 500, mag_rate_hz: 100}
steps:
  - rest: {duration_s: 3}
  - label: "Yaw+"
    turn: {angle_deg: 90, rate_dps: 45, accel_dps2: 90, profile: s_curve}
  - rest: {duration_s: 3}
algorithms: [strapdown, ikz, ikz_cf, hikz, eskf]
metrics:
  - {name: max_abs_yaw_error_turns, algorithm: eskf, max: 0.02}
references:
  - {source: "thesis Table 4.1", algorithm: ikz, metric: max_abs_yaw_error_turns, value: 0.0873, unit: rad}
  - {source: "thesis Table 4.1", algorithm: hikz, metric: max_abs_yaw_error_turns, value: 0.0363, unit: rad}
