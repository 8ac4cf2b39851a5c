/// MPU-9250 / AK8963 streamer: sensor setup, data-ready interrupt, commands and frames.
#ifndef RIG_IMU_H
#define RIG_IMU_H

#define RIG_IMU_FW_MAJOR 1
#define RIG_IMU_FW_MINOR 0
#define RIG_IMU_FW_PATCH 0

void imu_setup();
void imu_loop();

#endif  // RIG_IMU_H
