# Linear table: +0.2 m along x between rests (thesis chapter 4, the X+ test).
schema_version: 1
name: linear_x_plus
description: "linear table: +0.2 m along x, S-curve profile, between 3 s rests"
site: {name: Mexicali, latitude_deg: 32.62, longitude_deg: -115.45, height_m: 10, date: 2026-07-01}
tables:
  linear:
    has_y: true
    x: {min_m: -0.3, max_m: 0.3, max_speed_mps: 0.2, max_accel_mps2: 1.0}
mount: {on: linear, table_heading_deg: 0}
imu: {accel_range_g: 4, gyro_range_dps: 500, dlpf_config: 1, rate_hz: 500, mag_rate_hz: 100}
steps:
  - label: opening rest
    rest: {duration_s: 3}
  - label: X+ move
    move: {axis: x, distance_m: 0.2, speed_mps: 0.1, accel_mps2: 0.2, profile: s_curve}
  - rest: {duration_s: 3}
algorithms: [strapdown, ikz, ikz_cf, hikz, eskf]
metrics:
  - {name: final_position_error, algorithm: hikz, max: 0.15}
  - {name: final_position_error, algorithm: "*", min: 0, max: 1.0}
repetitions: 5
seed: 42
