# Tilt stage: 20 deg of pitch and back, as in the IKZ/CF tilt tests.
schema_version: 1
name: tilt_wedge
tables:
  tilt: {max_tilt_deg: 60, max_rate_dps: 30, max_accel_dps2: 60}
mount: {on: tilt}
steps:
  - rest: {duration_s: 3}
  - tilt: {pitch_deg: 20, rate_dps: 10}
  - rest: {duration_s: 3}
  - tilt: {pitch_deg: 0}
  - rest: {duration_s: 3}
algorithms: [ikz_cf, hikz]
