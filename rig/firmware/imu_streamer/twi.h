/// Polled I2C master on the ATmega328P's TWI (A4 = SDA, A5 = SCL) at 400 kHz, with a timeout on
/// every bus step so a missing sensor is reported instead of hanging the firmware.
#ifndef RIG_TWI_H
#define RIG_TWI_H

#include <stdint.h>

void twi_begin();
/// Writes `value` to register `reg` of the 7-bit address. False on NACK or timeout.
bool twi_write_register(uint8_t address, uint8_t reg, uint8_t value);
/// Reads `count` registers from `reg` on (burst, repeated start). False on NACK or timeout.
bool twi_read_registers(uint8_t address, uint8_t reg, uint8_t* out, uint8_t count);

#endif  // RIG_TWI_H
