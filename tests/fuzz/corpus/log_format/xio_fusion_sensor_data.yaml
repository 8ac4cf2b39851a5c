# x-io Technologies' example log (github.com/xioTechnologies/Fusion, Examples/Python/sensor_data.csv;
# MIT, (c) 2021 x-io Technologies): 135 s at 100 Hz, three full yaw turns, static start and end.
#   rig replay --input ../shared/data/xio_fusion_sensor_data/sensor_data.csv \
#              --format scenarios/formats/xio_fusion_sensor_data.yaml --out results/replay-xio
schema_version: 1
name: xio_fusion_sensor_data
description: x-io IMU (model not stated), 100 Hz, gyro deg/s, accel g, magnetometer uT at about 20 Hz
delimiter: ","
header: true
time:
  column: "Time (s)"
  unit: s
gyroscope:
  columns: ["Gyroscope X (deg/s)", "Gyroscope Y (deg/s)", "Gyroscope Z (deg/s)"]
  unit: deg/s
accelerometer:
  columns: ["Accelerometer X (g)", "Accelerometer Y (g)", "Accelerometer Z (g)"]
  unit: g
magnetometer:
  columns: ["Magnetometer X (uT)", "Magnetometer Y (uT)", "Magnetometer Z (uT)"]
  unit: uT
  # The magnetometer updates at about 20 Hz and the log repeats its last value in between.
  only_changed_values: true
# The sensor's axes are x forward, y left, z up (Fusion's North-West-Up convention): at rest
# the accelerometer reads +1 g on z (specific force, as rig expects) and the field's vertical
# component is negative on z (it points down in the northern hemisphere). Body is FRD.
sensor_to_body: [+x, -y, -z]
# rest_window_s is left out: the log is still for its first ~14 s and the detector finds it.
# site is left out: the recording site is not stated (the default site is used; the replay
# test judges heading relative to the start, which does not depend on the declination).
