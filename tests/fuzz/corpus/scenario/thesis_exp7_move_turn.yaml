# Thesis chapter 4, experiment 7: the rotary plate on the linear table, 0.2 m along x and
# +90 deg of yaw at the same time. The thesis reports no number for it in Table 4.1.
schema_version: 1
name: exp7_move_turn
description: "thesis experiment 7: 0.2 m along x and +90 deg at once"
site: {name: Mexicali, latitude_deg: 32.62, longitude_deg: -115.45, height_m: 0, date: 2026-06-01}
tables:
  linear: {}
  rotary: {}
mount: {on: rotary_on_linear}
imu: {accel_range_g: 4, gyro_range_dps: 500, dlpf_config: 1, rate_hz: 500, mag_rate_hz: 100}
steps:
  - rest: {duration_s: 3}
  - label: "X+ and Yaw+"
    move_turn:
      move: {axis: x, distance_m: 0.2, speed_mps: 0.1, accel_mps2: 0.2, profile: s_curve}
      turn: {angle_deg: 90, rate_dps: 45, accel_dps2: 90, profile: s_curve}
  - rest: {duration_s: 3}
algorithms: [strapdown, ikz, ikz_cf, hikz, eskf]
metrics:
  - {name: final_position_error, algorithm: eskf, max: 0.05}
