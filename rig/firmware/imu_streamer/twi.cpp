/// Polled TWI master.
#include "twi.h"

#include <avr/io.h>
#include <util/twi.h>

namespace {

/// Waits for TWINT; false after ~1 ms (a byte at 400 kHz takes 23 us). First lets the write of
/// TWINT = 1 take effect (immediate on silicon; simavr clears the flag a little later).
bool wait() {
  for (uint8_t i = 0; i < 40 && (TWCR & _BV(TWINT)); ++i) {
  }
  for (uint16_t i = 0; i < 4000; ++i)
    if (TWCR & _BV(TWINT)) return true;
  return false;
}

void stop() { TWCR = _BV(TWINT) | _BV(TWEN) | _BV(TWSTO); }

/// START (or repeated START) and the address; true when the slave acknowledged it. Besides the
/// datasheet's SLA+W/SLA+R ACK codes, 0x28/0x50 (data ACK) are accepted too: simavr 1.6's TWI
/// reports those after an acknowledged address, a real TWI never does.
bool start(uint8_t address_rw, uint8_t ack_status) {
  TWCR = _BV(TWINT) | _BV(TWSTA) | _BV(TWEN);
  if (!wait()) return false;
  const uint8_t s = TW_STATUS;
  if (s != TW_START && s != TW_REP_START) return false;
  TWDR = address_rw;
  TWCR = _BV(TWINT) | _BV(TWEN);
  // wait for the address phase to end (simavr raises TWINT before it updates the status)
  uint8_t a = s;
  for (uint16_t i = 0; i < 4000 && (a == TW_START || a == TW_REP_START); ++i)
    a = (TWCR & _BV(TWINT)) ? TW_STATUS : s;
  if (a == TW_START || a == TW_REP_START) return false;
  return a == ack_status || a == (ack_status == TW_MT_SLA_ACK ? TW_MT_DATA_ACK : TW_MR_DATA_ACK);
}

bool write_byte(uint8_t b) {
  TWDR = b;
  TWCR = _BV(TWINT) | _BV(TWEN);
  return wait() && TW_STATUS == TW_MT_DATA_ACK;
}

}  // namespace

void twi_begin() {
  PORTC |= _BV(PC4) | _BV(PC5);  // weak pull-ups (the breakout board has the real ones)
  TWSR = 0;                      // prescaler 1
  TWBR = 12;                     // SCL = 16 MHz / (16 + 2 * 12) = 400 kHz
  TWCR = _BV(TWEN);
}

bool twi_write_register(uint8_t address, uint8_t reg, uint8_t value) {
  const bool ok = start(static_cast<uint8_t>(address << 1), TW_MT_SLA_ACK) && write_byte(reg) &&
                  write_byte(value);
  stop();
  return ok;
}

bool twi_read_registers(uint8_t address, uint8_t reg, uint8_t* out, uint8_t count) {
  bool ok = start(static_cast<uint8_t>(address << 1), TW_MT_SLA_ACK) && write_byte(reg) &&
            start(static_cast<uint8_t>((address << 1) | 1u), TW_MR_SLA_ACK);
  for (uint8_t i = 0; ok && i < count; ++i) {
    const bool last = i + 1u == count;
    TWCR = static_cast<uint8_t>(_BV(TWINT) | _BV(TWEN) | (last ? 0 : _BV(TWEA)));
    ok = wait() && TW_STATUS == (last ? TW_MR_DATA_NACK : TW_MR_DATA_ACK);
    out[i] = TWDR;
  }
  stop();
  return ok;
}
