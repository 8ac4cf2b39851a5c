# Rotary plate on the linear table: +0.2 m and +90 deg at once (thesis experiment 7).
schema_version: 1
name: combined_move_turn
description: "experiment 7: +0.2 m along x while turning +90 deg"
tables:
  linear: {}
  rotary: {}
mount: {on: rotary_on_linear}
steps:
  - rest: {duration_s: 3}
  - label: move and turn
    move_turn:
      move: {axis: x, distance_m: 0.2, speed_mps: 0.1, accel_mps2: 0.2}
      turn: {angle_deg: 90, rate_dps: 45, accel_dps2: 90}
  - rest: {duration_s: 3}
algorithms: [ikz, hikz, eskf]
