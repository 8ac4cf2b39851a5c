/// Command interpreter, safety (alarms, limit switches, dead-man) and reporting of the table
/// controller.
#ifndef RIG_CONTROLLER_H
#define RIG_CONTROLLER_H

#define RIG_TABLE_FW_MAJOR 1
#define RIG_TABLE_FW_MINOR 2
#define RIG_TABLE_FW_PATCH 0

void controller_setup();
void controller_loop();

#endif  // RIG_CONTROLLER_H
