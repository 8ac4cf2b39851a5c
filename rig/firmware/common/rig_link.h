/// Link layer shared by the rig's two Arduino firmwares (protocols/README.md sections 1-5):
/// a 500000-baud USART driver with its own receive and transmit interrupts and ring buffers,
/// real-time bytes handled in the receive interrupt, binary frames up, command lines down with
/// sequence numbers, CRC-16 and exactly one ACK per line.
///
/// Plain AVR C++ (no Arduino Serial): the sketches link it through a symlink in their folder.
#ifndef RIG_LINK_H
#define RIG_LINK_H

#include <stdint.h>

#include "rig_protocol.h"

/// Receive ring size in bytes; reported to the host as rx_buffer_bytes in HELLO.
#define RIG_LINK_RX_BYTES 128u
/// Transmit ring size in bytes (a power of two).
#define RIG_LINK_TX_BYTES 256u

/// One command line as parsed by rig_link_poll().
struct RigLine {
  uint8_t seq;                 ///< the line's sequence number (0 when it could not be read)
  uint8_t code;                ///< RIG_CODE_OK, or CRC / SYNTAX / OVERFLOW found while parsing
  char verb[12];               ///< NUL-terminated verb (upper case letters and digits)
  uint8_t argc;                ///< number of integer arguments
  int32_t args[RIG_MAX_ARGS];  ///< the arguments, device units
  /// PDATA only: its samples argument (4 upper-case hex digits per int16, low byte first, at
  /// most 16 samples), pointing into the link's line buffer, valid until the next
  /// rig_link_poll(); nullptr when the line has none. It is not counted in argc.
  const char* hex;
  uint8_t hex_length;  ///< characters at `hex` (a multiple of 4, 4..64)
};

/// Called from the receive interrupt for every byte 0x80-0xFF (real-time bytes). Each firmware
/// defines it; it must be short (it runs with interrupts off).
void rig_realtime_byte(uint8_t byte);

/// Sets up the USART (500000 baud, U2X, 8N1) and Timer1 as the device clock (2 MHz ticks).
void rig_link_begin();

/// Device time: 2 MHz ticks of Timer1, 32 bits (wraps every 35.8 min). Safe from any context.
uint32_t rig_ticks();
/// Device time in microseconds, 32 bits (wraps every 71.6 min). Safe from any context.
uint32_t rig_micros();
/// Microseconds of a tick stamp taken by rig_ticks() (same epoch as rig_micros()).
uint32_t rig_ticks_to_micros(uint32_t ticks);

/// Assembles the next complete line from the receive ring. Returns true when one is ready in
/// `line` (with line.code telling whether it parsed). Never blocks.
bool rig_link_poll(RigLine& line);
/// True when bytes are waiting in the receive ring.
bool rig_link_rx_pending();
/// True while the transmit ring still holds bytes.
bool rig_link_tx_busy();

/// Applies the sequence rules to a parsed line. Returns true when the line must be executed
/// (the caller then answers with rig_link_ack()); otherwise the ACK has already been sent
/// (CRC, SYNTAX before the seq, SEQUENCE, or a repeated ACK for a duplicate).
bool rig_link_accept(const RigLine& line);
/// Sends the ACK of the line being executed and remembers it for duplicates.
void rig_link_ack(const RigLine& line, uint8_t code, uint16_t info);
/// HELLO handling common to both devices: resets the expected seq to seq + 1 and the frame
/// counter to 0. Returns false (and answers ACK VERSION) when the host speaks another major
/// or a newer minor; on true the caller sends ACK OK and its HELLO frame.
bool rig_link_hello(const RigLine& line);

/// Queues one frame (blocks while the transmit ring is full; main-loop context only).
void rig_send_frame(uint8_t type, const void* payload, uint8_t length);
/// The HELLO frame (protocols/README.md section 4): protocol version, device kind, firmware
/// version, config CRC, clock rate, receive buffer size and the name (at most 16 characters).
void rig_send_hello(uint8_t device_kind, uint8_t fw_major, uint8_t fw_minor, uint8_t fw_patch,
                    uint16_t config_crc, const char* name);
/// Sends a CLOCK frame stamped now.
void rig_send_clock();

/// Microseconds stamp of the last valid byte from the host (a line with a good CRC, or a
/// real-time byte). Used by the dead-man timers.
/// Microseconds since the host's last valid byte (line or real-time byte), never negative: the
/// stamp is read before the clock, so a byte arriving between the two reads cannot make the
/// unsigned difference wrap to ~71 minutes and trip the dead-man.
uint32_t rig_link_silent_us();
uint32_t rig_link_last_host_us();
/// Marks the host as alive now (the receive interrupt calls it for real-time bytes).
void rig_link_touch_from_isr();
/// Bytes >= 0x80 that are not real-time bytes, discarded and counted.
uint16_t rig_link_discarded_bytes();

/// Little-endian helpers for payloads.
inline void rig_put_u16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
inline void rig_put_u32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
  p[2] = static_cast<uint8_t>(v >> 16);
  p[3] = static_cast<uint8_t>(v >> 24);
}

/// CRC-16/CCITT-FALSE update (the same as avr-libc's _crc_xmodem_update with init 0xFFFF).
uint16_t rig_crc16(uint16_t crc, const uint8_t* data, uint8_t length);

#endif  // RIG_LINK_H
