# Thesis section 4.2: the NEMA-stepper shaking table oscillates for 5 s at 4.87 Hz, then rests
# for 5 s; the IMU sits on top of the two-storey structure, its x axis along the shaking axis.
# The commanded stroke is the same at every frequency (the firmware moves the platform the same
# number of steps); the thesis does not state it, 12 mm is the largest structure stroke it
# reports rounded up. Tables 4.3/4.4 report the measured frequency and peak-to-peak.
schema_version: 1
name: shaker_4_87hz
description: "thesis shaking table: 4.87 Hz, 5 s shake, 5 s rest"
site: {name: Mexicali, latitude_deg: 32.62, longitude_deg: -115.45, height_m: 0, date: 2026-06-01}
tables:
  shaker: {stroke_limit_mm: 30}
mount: {on: shaker}
imu: {accel_range_g: 8, gyro_range_dps: 500, dlpf_config: 1, rate_hz: 500, mag_rate_hz: 100}
steps:
  - rest: {duration_s: 3}
  - label: "4.87 Hz"
    sine: {frequency_hz: 4.87, stroke_mm: 12, cycles: 24, ramp_s: 0.3}
  - rest: {duration_s: 5}
algorithms: [strapdown, ikz, ikz_cf, hikz, eskf, shm]

