# Shaking table: a 6.25 Hz sine of 11.6 mm peak-to-peak stroke under the two-mass structure.
schema_version: 1
name: shaker_sine
description: "shaking table: 6.25 Hz, 11.6 mm stroke, 31 cycles"
tables:
  shaker:
    stroke_limit_mm: 30
    stepper: {steps_per_rev: 200, microstepping: 16, mm_per_rev: 40, max_step_rate_hz: 40000}
    structure: {m1_kg: 0.5, m2_kg: 0.5, k1_Npm: 2500, k2_Npm: 2500, zeta: 0.02}
mount: {on: shaker}
imu: {accel_range_g: 8, gyro_range_dps: 500, rate_hz: 500}
steps:
  - rest: {duration_s: 2}
  - sine: {frequency_hz: 6.25, stroke_mm: 11.6, cycles: 31, ramp_s: 0.5}
  - rest: {duration_s: 2}
