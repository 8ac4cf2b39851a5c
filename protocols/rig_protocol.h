/* The code table of the rig's wire protocols, shared by the firmware (C/C++ for AVR, Arduino
 * sketches include it through a symlink in their folder), the host and the documentation
 * (protocols/README.md lists the same codes; a test checks the two agree).
 *
 * Plain C99-compatible: macros and enums only, no C++ library, no 64-bit types.
 * Every multi-byte field on the wire is little-endian (the AVR's own order), except the
 * MPU-9250 accel/temp/gyro registers, which are copied as the chip sends them (big-endian).
 */
#ifndef RIG_PROTOCOL_H
#define RIG_PROTOCOL_H

/* ---- versions ------------------------------------------------------------------------------ */
/* protocol version = major << 8 | minor. A host accepts a device whose major equals its own and
 * whose minor is at least the host's; anything else is refused naming both versions. */
#define RIG_PROTOCOL_MAJOR 1
#define RIG_PROTOCOL_MINOR 0
#define RIG_PROTOCOL_VERSION ((RIG_PROTOCOL_MAJOR << 8) | RIG_PROTOCOL_MINOR)

/* ---- physical layer ------------------------------------------------------------------------ */
/* 500000 baud is exact on a 16 MHz AVR (U2X = 1, UBRR = 3). 8 data bits, no parity, 1 stop. */
#define RIG_BAUD 500000UL
#define RIG_DEVICE_CLOCK_HZ 1000000UL /* device timestamps: microseconds, 32-bit, wrapping */

/* ---- host -> device: command lines ----------------------------------------------------------
 * "<seq> <VERB> [<int> ...] *<CRC>\n": printable ASCII, seq 0..255 in decimal, integer
 * arguments in device units, CRC = CRC-16/CCITT-FALSE of every byte before the '*', in four
 * upper-case hex digits. At most RIG_MAX_LINE bytes including the '\n'. */
#define RIG_MAX_LINE 96
#define RIG_MAX_ARGS 8
/* PDATA carries at most this many int16 samples (4 hex digits each) after its index. */
#define RIG_PDATA_MAX_SAMPLES 16

/* Command verbs: one string each, and the verbs each firmware answers (protocols/README.md
 * sections 6 and 7 list the same; a test checks that they agree). The firmware compares a line's
 * verb with RIG_VERB_<NAME>, so that a verb outside this table does not compile. */
#define RIG_VERB_HELLO "HELLO"
#define RIG_VERB_CLOCK "CLOCK"
#define RIG_VERB_STATUS "STATUS"
#define RIG_VERB_CONFIG "CONFIG"
#define RIG_VERB_ENABLE "ENABLE"
#define RIG_VERB_DEADMAN "DEADMAN"
#define RIG_VERB_HOME "HOME"
#define RIG_VERB_MOVE "MOVE"
#define RIG_VERB_SINE "SINE"
#define RIG_VERB_PLAY "PLAY"
#define RIG_VERB_PDATA "PDATA"
#define RIG_VERB_STOP "STOP"
#define RIG_VERB_UNLOCK "UNLOCK"
#define RIG_VERB_IMUCFG "IMUCFG"
#define RIG_VERB_MAGCFG "MAGCFG"
#define RIG_VERB_STREAM "STREAM"
/* X(NAME) for each verb: RIG_VERB_##NAME is its string. */
/* Laid out by hand: clang-format 14 lays these lists out differently on each pass. */
/* clang-format off */
#define RIG_TABLE_VERBS(X) \
  X(HELLO) X(CLOCK) X(STATUS) X(CONFIG) X(ENABLE) X(DEADMAN) X(HOME) X(MOVE) X(SINE) X(PLAY) \
  X(PDATA) X(STOP) X(UNLOCK)
#define RIG_IMU_VERBS(X) \
  X(HELLO) X(CLOCK) X(STATUS) X(DEADMAN) X(IMUCFG) X(MAGCFG) X(STREAM) X(UNLOCK)
/* clang-format on */

/* ---- host -> device: real-time bytes (0x80-0xFF never occur in a line) ----------------------
 * Acted on in the receive interrupt, never buffered: they work when the line buffer is full. */
#define RIG_RT_ESTOP 0x85u     /* stop every axis now, disable drivers, latch ALARM_ESTOP */
#define RIG_RT_HOLD 0x86u      /* decelerate every axis to rest, keep position (state HOLD) */
#define RIG_RT_RESUME 0x87u    /* continue the held motion */
#define RIG_RT_STATUS 0x88u    /* send a STATUS frame now */
#define RIG_RT_HEARTBEAT 0x89u /* resets the dead-man timer (any valid line does too) */

/* ---- device -> host: frames -----------------------------------------------------------------
 * 0xA5 | LEN | TYPE | SEQ_L SEQ_H | PAYLOAD[LEN] | CRC_L CRC_H
 * CRC-16/CCITT-FALSE over LEN, TYPE, SEQ and PAYLOAD. SEQ counts every frame the device sends
 * (16 bit, wrapping); the host finds lost frames as gaps and drops repeated SEQs. */
#define RIG_FRAME_SYNC 0xA5u
#define RIG_FRAME_MAX_PAYLOAD 60u
#define RIG_FRAME_OVERHEAD 7u /* sync, len, type, seq(2), crc(2) */

/* Frame types (device -> host). Payload layouts in protocols/README.md. */
#define RIG_FRAME_TYPES(X)                                                                    \
  X(0x01, HELLO, "identity: protocol and firmware versions, config CRC, clock rate, name")    \
  X(0x02, ACK, "reply to one command line: its seq, a code, the next expected seq, info")     \
  X(0x03, STATUS, "state, alarm, switches and every axis's position and rate")                \
  X(0x04, EVENT, "motion start/done, homed, hold, alarm: device time and step count")         \
  X(0x05, CLOCK, "the device clock when the frame was queued, for clock mapping")             \
  X(0x10, IMU_SAMPLE, "MPU-9250 ACCEL_XOUT_H..GYRO_ZOUT_L (14 bytes) at the data-ready time") \
  X(0x11, MAG_SAMPLE, "AK8963 HXL..ST2 (7 bytes) with the device time of the read")           \
  X(0x12, IMU_CONFIG, "ranges, filter, rate divider, AK8963 mode and ASA, WHO_AM_I values")   \
  X(0x7F, LOG, "free text for people (never parsed)")

/* Device kinds in HELLO. */
#define RIG_DEVICE_TABLE 1u
#define RIG_DEVICE_IMU 2u

/* Controller states in STATUS. */
#define RIG_STATES(X)                                                  \
  X(0, IDLE, "no motion; commands accepted")                           \
  X(1, MOVING, "at least one axis executing MOVE, SINE, PLAY or HOME") \
  X(2, HOLD, "decelerated to rest by HOLD; RESUME continues")          \
  X(3, ALARM, "latched fault; motion refused until UNLOCK")            \
  X(4, STREAMING, "IMU streamer: frames flowing")

/* EVENT kinds. */
#define RIG_EVENTS(X)                                                              \
  X(1, MOTION_START, "first step pulse of a MOVE/SINE/PLAY/HOME")                  \
  X(2, MOTION_DONE, "last step pulse issued; position and step count as executed") \
  X(3, HOMED, "home switch found; position set to the axis minimum")               \
  X(4, HELD, "HOLD reached rest")                                                  \
  X(5, RESUMED, "RESUME restarted the motion")                                     \
  X(6, ALARM, "an alarm latched (code in the event)")                              \
  X(7, ABORTED, "motion stopped before its end by STOP or an alarm")

/* One table of error and alarm codes: replies (ACK code) 1-31, latched alarms 32-63. */
#define RIG_CODES(X)                                                                     \
  X(0, OK, "accepted")                                                                   \
  X(1, CRC, "line CRC does not match")                                                   \
  X(2, SEQUENCE, "seq is neither the expected one nor a repeat of the last")             \
  X(3, SYNTAX, "unknown verb, missing or malformed argument")                            \
  X(4, RANGE, "argument outside its allowed range")                                      \
  X(5, SOFT_LIMIT, "target outside the configured travel")                               \
  X(6, BUSY, "axis already in motion")                                                   \
  X(7, LOCKED, "refused: an alarm is latched (UNLOCK first)")                            \
  X(8, NOT_HOMED, "axis with a home switch must be homed first")                         \
  X(9, RATE_LIMIT, "rate or acceleration beyond the configured maximum")                 \
  X(10, OVERFLOW, "line longer than RIG_MAX_LINE or receive buffer overrun")             \
  X(11, VERSION, "HELLO asked for a protocol this firmware does not speak")              \
  X(12, BUFFER_FULL, "playback data beyond the free space")                              \
  X(13, NO_SENSOR, "IMU: WHO_AM_I mismatch or no answer on I2C")                         \
  X(14, NOT_CONFIGURED, "axis used before CONFIG")                                       \
  X(32, ALARM_ESTOP, "real-time e-stop received")                                        \
  X(33, ALARM_HARD_LIMIT, "a limit switch closed during motion")                         \
  X(34, ALARM_DEADMAN, "no byte from the host within the dead-man timeout while moving") \
  X(35, ALARM_UNDERRUN, "playback buffer ran dry")                                       \
  X(36, ALARM_SENSOR_LOST, "IMU stopped answering on I2C")                               \
  X(37, ALARM_STEP_OVERRUN, "step generator could not keep the commanded rate")

#define RIG_ENUM_ENTRY_(value, name, text) RIG_CODE_##name = value,
enum rig_code { RIG_CODES(RIG_ENUM_ENTRY_) RIG_CODE_END_ };
#undef RIG_ENUM_ENTRY_
#define RIG_ENUM_ENTRY_(value, name, text) RIG_FRAME_##name = value,
enum rig_frame_type { RIG_FRAME_TYPES(RIG_ENUM_ENTRY_) RIG_FRAME_END_ };
#undef RIG_ENUM_ENTRY_
#define RIG_ENUM_ENTRY_(value, name, text) RIG_STATE_##name = value,
enum rig_state { RIG_STATES(RIG_ENUM_ENTRY_) RIG_STATE_END_ };
#undef RIG_ENUM_ENTRY_
#define RIG_ENUM_ENTRY_(value, name, text) RIG_EVENT_##name = value,
enum rig_event { RIG_EVENTS(RIG_ENUM_ENTRY_) RIG_EVENT_END_ };
#undef RIG_ENUM_ENTRY_

/* ---- pins (Arduino Uno numbering), shared by firmware, emulator and wiring docs ------------ */
/* Uno pin -> ATmega328P port ('D': D0-D7, 'B': D8-D13, 'C': A0-A5 = 14-19) and bit: the
 * firmware compiles its port bits from these (a pin moved off the port its code drives fails
 * the build), the emulator its pin numbering (rig/emulator/avr_device.h, uno_pin). */
#define RIG_UNO_PORT(pin) ((pin) < 8 ? 'D' : (pin) < 14 ? 'B' : 'C')
#define RIG_UNO_BIT(pin) ((pin) < 8 ? (pin) : (pin) < 14 ? (pin)-8 : (pin)-14)
/* table_controller: two axes */
#define RIG_PIN_STEP0 2
#define RIG_PIN_DIR0 5
#define RIG_PIN_STEP1 3
#define RIG_PIN_DIR1 6
#define RIG_PIN_ENABLE 8 /* active low, both drivers */
#define RIG_PIN_LIMIT_MIN0 9
#define RIG_PIN_LIMIT_MAX0 10
#define RIG_PIN_LIMIT_MIN1 11
#define RIG_PIN_LIMIT_MAX1 12 /* switches to ground, internal pull-ups: low = closed */
/* imu_streamer: MPU-9250 INT on INT0, I2C on A4 (SDA) / A5 (SCL) */
#define RIG_PIN_IMU_INT 2
#define RIG_MPU9250_I2C_ADDRESS 0x68u
#define RIG_AK8963_I2C_ADDRESS 0x0Cu

#endif /* RIG_PROTOCOL_H */
