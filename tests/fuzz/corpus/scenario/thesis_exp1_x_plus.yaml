# Thesis chapter 4, experiment 1: the graduated linear table moves the IMU 0.2 m along x.
# Table 4.1 reports the final position error of IKZ and HIKZ (metres, for a 0.2 m move).
schema_version: 1
name: exp1_x_plus
description: "thesis experiment 1 (X+): linear table, 0.2 m along x"
site: {name: Mexicali, latitude_deg: 32.62, longitude_deg: -115.45, height_m: 0, date: 2026-06-01}
tables:
  linear: {}
mount: {on: linear}
imu: {accel_range_g: 4, gyro_range_dps: 500, dlpf_config: 1, rate_hz: 500, mag_rate_hz: 100}
steps:
  - rest: {duration_s: 3}
  - label: "X+"
    move: {axis: x, distance_m: 0.2, speed_mps: 0.1, accel_mps2: 0.2, profile: s_curve}
  - rest: {duration_s: 3}
algorithms: [strapdown, ikz, ikz_cf, hikz, eskf]
metrics:
  - {name: final_position_error, algorithm: eskf, max: 0.05}
references:
  - {source: "thesis Table 4.1", algorithm: ikz, metric: final_position_error, value: 0.2418, unit: m}
  - {source: "thesis Table 4.1", algorithm: hikz, metric: final_position_error, value: 0.1132, unit: m}
