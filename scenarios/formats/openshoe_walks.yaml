# OpenShoe foot-mounted walks (KTH, 2010; ISC licence): a MicroStrain 3DX-GX2 in the sole of a
# shoe, 250 Hz, closed loops of about 80 m that end within 1 cm of their start. One file per walk:
#   rig replay --input ../shared/data/openshoe_walks/data_inert_30.txt \
#              --format scenarios/formats/openshoe_walks.yaml --out results/replay-walk30
schema_version: 1
name: openshoe_walks
description: MicroStrain 3DX-GX2 foot-mounted (OpenShoe), accel g, gyro rad/s, 250 Hz
# whitespace-aligned; a blank line, "Inertial data.", a blank line and a "Header:" line whose
# column names contain blanks: the columns are given by number
delimiter: space
skip_lines: 4
header: false
# 1: 0xcb, 2-4: a_x a_y a_z [g], 5-7: ar_x ar_y ar_z [rad/s], 8 counter, 9 checksum, 10 sample
# number, 11: filtered time stamp [s], 12 unfiltered, 13 predicted, 14 rate [Hz], 15-17: m_x m_y
# m_z [gauss, sometimes +nan]
time:
  column: 11
  unit: s
gyroscope:
  columns: [5, 6, 7]
  unit: rad/s
accelerometer:
  columns: [2, 3, 4]
  unit: g
# The magnetometer is left out: in a shoe it reads the foot's and the floor's steel more than
# the Earth, and its +nan cells would drop IMU rows with them.
# z points up in the shoe (+1 g on z at rest): body FRD is x forward, y right, z down.
sensor_to_body: [+x, -y, -z]
# KTH, Stockholm; the logs' time stamps are May 2010 (1274434249 s = 2010-05-21). Gravity comes
# from the latitude; no magnetic model is needed without a magnetometer.
site: {name: KTH Stockholm, latitude_deg: 59.35, longitude_deg: 18.07, height_m: 30, date: 2010-05-21}
# Every walk ends where it started: the record scores the closure (final distance from the
# start over the estimated path length).
reference: {closed_loop: true}
