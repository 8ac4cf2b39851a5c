# IKZ/CF paper: the IMU rests on a 60 deg wedge (pitch) from the start; the complementary
# filter must read the initial tilt from gravity. The paper reads 60.01 deg (std ~0.03 deg).
schema_version: 1
name: tilt_60deg
description: "IKZ/CF tilt test: 60 deg wedge"
site: {name: Mexicali, latitude_deg: 32.62, longitude_deg: -115.45, height_m: 0, date: 2026-06-01}
tables:
  linear: {}
mount: {on: linear, pitch_deg: 60}
imu: {accel_range_g: 4, gyro_range_dps: 500, dlpf_config: 1, rate_hz: 500, mag_rate_hz: 100}
steps:
  - rest: {duration_s: 3}
  - rest: {duration_s: 7}
algorithms: [strapdown, ikz, ikz_cf, hikz, eskf]
metrics:
  - {name: final_pitch_deg, algorithm: ikz_cf, min: 59, max: 61}
references:
  - {source: "IKZ/CF paper", algorithm: ikz_cf, metric: final_pitch_deg, value: 60.01, unit: deg}
