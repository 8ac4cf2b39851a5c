# Thesis section 4.2: the NEMA-stepper shaking table oscillates for 5 s at 6.25 Hz, then rests
# for 5 s; the IMU sits on top of the two-storey structure, its x axis along the shaking axis.
# The commanded stroke is the same at every frequency (the firmware moves the platform the same
# number of steps); the thesis does not state it, 12 mm is the largest structure stroke it
# reports rounded up. Tables 4.3/4.4 report the measured frequency and peak-to-peak.
schema_version: 1
name: shaker_6_25hz
description: "thesis shaking table: 6.25 Hz, 5 s shake, 5 s rest"
site: {name: Mexicali, latitude_deg: 32.62, longitude_deg: -115.45, height_m: 0, date: 2026-06-01}
tables:
  shaker: {stroke_limit_mm: 30}
mount: {on: shaker}
imu: {accel_range_g: 8, gyro_range_dps: 500, dlpf_config: 1, rate_hz: 500, mag_rate_hz: 100}
steps:
  - rest: {duration_s: 3}
  - label: "6.25 Hz"
    sine: {frequency_hz: 6.25, stroke_mm: 12, cycles: 31, ramp_s: 0.3}
  - rest: {duration_s: 5}
algorithms: [strapdown, ikz, ikz_cf, hikz, eskf, shm]
references:
  - {source: "thesis Table 4.3", algorithm: shm, metric: dominant_frequency_1, value: 6.2546, unit: Hz}
  - {source: "thesis Table 4.4", algorithm: shm, metric: peak_to_peak_1, value: 0.0118851, unit: m}
  - {source: "thesis Table 4.4 (structure, camera)", algorithm: shm, metric: truth_peak_to_peak_1, value: 0.0116, unit: m}
