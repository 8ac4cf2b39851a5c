/// USART driver, device clock, frame writer and line reader of the rig firmwares.
#include "rig_link.h"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/pgmspace.h>
#include <string.h>

// ---- device clock: Timer1, normal mode, clk/8 = 2 MHz, overflow extends it to 32+ bits -------
static volatile uint32_t g_t1_overflows = 0;

ISR(TIMER1_OVF_vect) { g_t1_overflows = g_t1_overflows + 1; }

/// Reads TCNT1 and the overflow count consistently (interrupts off around it).
static inline void read_timer1(uint32_t& overflows, uint16_t& count) {
  const uint8_t sreg = SREG;
  cli();
  count = TCNT1;
  overflows = g_t1_overflows;
  // An overflow that happened after cli() is pending: count it if TCNT1 already wrapped.
  if ((TIFR1 & _BV(TOV1)) && count < 0x8000u) ++overflows;
  SREG = sreg;
}

uint32_t rig_ticks() {
  uint32_t overflows;
  uint16_t count;
  read_timer1(overflows, count);
  return (overflows << 16) | count;
}

uint32_t rig_micros() {
  uint32_t overflows;
  uint16_t count;
  read_timer1(overflows, count);
  return (overflows << 15) + (count >> 1);
}

// ---- USART0 with ring buffers ----------------------------------------------------------------
static volatile uint8_t g_rx[RIG_LINK_RX_BYTES];
static volatile uint8_t g_rx_head = 0;  // written by the ISR
static volatile uint8_t g_rx_tail = 0;  // written by the main loop
static volatile bool g_rx_overrun = false;
static volatile uint8_t g_tx[RIG_LINK_TX_BYTES];
static volatile uint8_t g_tx_head = 0;  // written by the main loop
static volatile uint8_t g_tx_tail = 0;  // written by the ISR
static volatile uint32_t g_last_host_us = 0;
static volatile uint16_t g_discarded = 0;

static_assert(RIG_LINK_TX_BYTES == 256u, "the transmit ring indexes wrap as uint8_t");

ISR(USART_RX_vect) {
  const uint8_t status = UCSR0A;
  const uint8_t byte = UDR0;
  if (status & (_BV(FE0) | _BV(DOR0))) g_rx_overrun = true;
  if (byte >= 0x80u) {
    if (byte >= RIG_RT_ESTOP && byte <= RIG_RT_HEARTBEAT) {
      rig_link_touch_from_isr();
      rig_realtime_byte(byte);
    } else {
      g_discarded = static_cast<uint16_t>(g_discarded + 1u);
    }
    return;
  }
  const uint8_t next = static_cast<uint8_t>((g_rx_head + 1u) % RIG_LINK_RX_BYTES);
  if (next == g_rx_tail) {
    g_rx_overrun = true;  // ring full: the byte is lost, the line it belongs to gets OVERFLOW
    return;
  }
  g_rx[g_rx_head] = byte;
  g_rx_head = next;
}

ISR(USART_UDRE_vect) {
  if (g_tx_head == g_tx_tail) {
    UCSR0B &= static_cast<uint8_t>(~_BV(UDRIE0));
    return;
  }
  UDR0 = g_tx[g_tx_tail];
  g_tx_tail = static_cast<uint8_t>(g_tx_tail + 1u);
}

void rig_link_begin() {
  // Timer1: normal mode, clk/8.
  TCCR1A = 0;
  TCCR1B = _BV(CS11);
  TCCR1C = 0;
  TCNT1 = 0;
  TIFR1 = 0xFF;  // drop flags left by the Arduino core's PWM setup of Timer1
  TIMSK1 = _BV(TOIE1);
  // USART0: 500000 baud exact at 16 MHz with U2X (UBRR = 16e6 / (8 * 500000) - 1 = 3).
  UCSR0A = _BV(U2X0);
  UBRR0H = 0;
  UBRR0L = 3;
  UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
  UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);
}

bool rig_link_rx_pending() { return g_rx_head != g_rx_tail; }
bool rig_link_tx_busy() { return g_tx_head != g_tx_tail || !(UCSR0A & _BV(TXC0)); }
uint32_t rig_link_last_host_us() {
  const uint8_t sreg = SREG;
  cli();
  const uint32_t t = g_last_host_us;
  SREG = sreg;
  return t;
}
uint32_t rig_link_silent_us() {
  const uint32_t last = rig_link_last_host_us();
  const uint32_t now = rig_micros();
  const int32_t silent = static_cast<int32_t>(now - last);
  return silent > 0 ? static_cast<uint32_t>(silent) : 0u;
}
void rig_link_touch_from_isr() { g_last_host_us = rig_micros(); }
uint16_t rig_link_discarded_bytes() { return g_discarded; }

static void tx_byte(uint8_t byte) {
  const uint8_t next = static_cast<uint8_t>(g_tx_head + 1u);
  while (next == g_tx_tail) {
    // Ring full: the UDRE interrupt drains it (interrupts are on in the main loop).
  }
  g_tx[g_tx_head] = byte;
  g_tx_head = next;
}

// ---- frames -----------------------------------------------------------------------------------
static uint16_t g_frame_seq = 0;

uint16_t rig_crc16(uint16_t crc, const uint8_t* data, uint8_t length) {
  for (uint8_t i = 0; i < length; ++i) {
    crc = static_cast<uint16_t>(crc ^ (static_cast<uint16_t>(data[i]) << 8));
    for (uint8_t b = 0; b < 8; ++b)
      crc = (crc & 0x8000u) ? static_cast<uint16_t>((crc << 1) ^ 0x1021u)
                            : static_cast<uint16_t>(crc << 1);
  }
  return crc;
}

void rig_send_frame(uint8_t type, const void* payload, uint8_t length) {
  if (length > RIG_FRAME_MAX_PAYLOAD) length = RIG_FRAME_MAX_PAYLOAD;
  uint8_t header[4] = {length, type, static_cast<uint8_t>(g_frame_seq),
                       static_cast<uint8_t>(g_frame_seq >> 8)};
  g_frame_seq = static_cast<uint16_t>(g_frame_seq + 1u);
  uint16_t crc = rig_crc16(0xFFFFu, header, 4);
  crc = rig_crc16(crc, static_cast<const uint8_t*>(payload), length);
  tx_byte(RIG_FRAME_SYNC);
  for (uint8_t i = 0; i < 4; ++i) tx_byte(header[i]);
  for (uint8_t i = 0; i < length; ++i) tx_byte(static_cast<const uint8_t*>(payload)[i]);
  tx_byte(static_cast<uint8_t>(crc));
  tx_byte(static_cast<uint8_t>(crc >> 8));
  UCSR0A = static_cast<uint8_t>(UCSR0A | _BV(TXC0));  // clear "transmit complete" (write 1)
  UCSR0B |= _BV(UDRIE0);
}

void rig_send_clock() {
  uint8_t payload[4];
  rig_put_u32(payload, rig_micros());
  rig_send_frame(RIG_FRAME_CLOCK, payload, sizeof payload);
}

// ---- command lines ----------------------------------------------------------------------------
static char g_line[RIG_MAX_LINE];
static uint8_t g_line_length = 0;
static bool g_line_overflow = false;

static bool is_digit(char c) { return c >= '0' && c <= '9'; }
static bool is_upper(char c) { return c >= 'A' && c <= 'Z'; }
static int8_t hex_value(char c) {
  if (is_digit(c)) return static_cast<int8_t>(c - '0');
  if (c >= 'A' && c <= 'F') return static_cast<int8_t>(c - 'A' + 10);
  return -1;
}

/// Reads the leading "seq " of a line; false when it is not 1-3 digits <= 255 and a space.
static bool parse_seq(const char* s, uint8_t n, uint8_t& i, uint8_t& seq) {
  uint16_t value = 0;
  uint8_t digits = 0;
  while (i < n && is_digit(s[i]) && digits < 4) {
    value = static_cast<uint16_t>(value * 10u + static_cast<uint16_t>(s[i] - '0'));
    ++i;
    ++digits;
  }
  if (digits == 0 || digits > 3 || value > 255u || i >= n || s[i] != ' ') return false;
  seq = static_cast<uint8_t>(value);
  ++i;
  return true;
}

/// Parses one line (without its LF) into `line`.
static void parse_line(const char* s, uint8_t n, RigLine& line) {
  line.seq = 0;
  line.code = RIG_CODE_SYNTAX;
  line.verb[0] = '\0';
  line.argc = 0;
  line.hex = nullptr;
  line.hex_length = 0;
  if (n > 0 && s[n - 1] == '\r') --n;
  uint8_t i = 0;
  uint8_t seq = 0;
  const bool seq_ok = parse_seq(s, n, i, seq);
  if (seq_ok) line.seq = seq;
  // "... SP * XXXX": the CRC covers every byte before the '*'.
  if (n < 7 || s[n - 5] != '*' || s[n - 6] != ' ') return;
  uint16_t crc_sent = 0;
  for (uint8_t k = 0; k < 4; ++k) {
    const int8_t h = hex_value(s[n - 4 + k]);
    if (h < 0) return;
    crc_sent = static_cast<uint16_t>((crc_sent << 4) | static_cast<uint8_t>(h));
  }
  const uint8_t body = static_cast<uint8_t>(n - 5);
  if (rig_crc16(0xFFFFu, reinterpret_cast<const uint8_t*>(s), body) != crc_sent) {
    line.code = RIG_CODE_CRC;
    return;
  }
  if (!seq_ok) return;
  // verb
  uint8_t v = 0;
  if (i >= body || !is_upper(s[i])) return;
  while (i < body && (is_upper(s[i]) || is_digit(s[i]))) {
    if (v + 1u >= sizeof line.verb) return;
    line.verb[v++] = s[i++];
  }
  line.verb[v] = '\0';
  // PDATA's second argument is its samples in hex (protocols/README.md section 6), not an int
  const bool pdata = strcmp_P(line.verb, PSTR(RIG_VERB_PDATA)) == 0;
  // arguments: each " int"; the last space (before '*') ends the list
  while (i < body - 1u) {
    if (s[i] != ' ') return;
    ++i;
    if (pdata && line.argc == 1 && line.hex == nullptr) {
      const uint8_t start = i;
      while (i < body && hex_value(s[i]) >= 0) ++i;
      const uint8_t length = static_cast<uint8_t>(i - start);
      if (length == 0 || length % 4u != 0 || length > 4u * RIG_PDATA_MAX_SAMPLES) return;
      line.hex = s + start;
      line.hex_length = length;
      continue;
    }
    bool negative = false;
    if (s[i] == '-') {
      negative = true;
      ++i;
    }
    uint32_t value = 0;
    uint8_t digits = 0;
    while (i < body && is_digit(s[i])) {
      const uint32_t d = static_cast<uint32_t>(s[i] - '0');
      if (value > (0x80000000UL - d) / 10u) return;  // beyond int32
      value = value * 10u + d;
      ++i;
      if (++digits > 10) return;
    }
    if (digits == 0 || line.argc >= RIG_MAX_ARGS) return;
    if (!negative && value > 0x7FFFFFFFUL) return;
    line.args[line.argc++] =
        negative ? -static_cast<int32_t>(value - 1u) - 1 : static_cast<int32_t>(value);
  }
  if (i != body - 1u || s[i] != ' ') return;
  line.code = RIG_CODE_OK;
}

bool rig_link_poll(RigLine& line) {
  while (g_rx_tail != g_rx_head) {
    const uint8_t byte = g_rx[g_rx_tail];
    g_rx_tail = static_cast<uint8_t>((g_rx_tail + 1u) % RIG_LINK_RX_BYTES);
    if (byte == '\n') {
      const bool overflow = g_line_overflow || g_rx_overrun;
      parse_line(g_line, g_line_length, line);
      if (overflow) line.code = RIG_CODE_OVERFLOW;
      if (line.code != RIG_CODE_CRC && line.code != RIG_CODE_OVERFLOW)
        g_last_host_us = rig_micros();
      g_line_length = 0;
      g_line_overflow = false;
      g_rx_overrun = false;
      return true;
    }
    if (g_line_length + 1u >= RIG_MAX_LINE) {
      g_line_overflow = true;  // keep the first bytes (the seq), drop the rest up to the LF
      continue;
    }
    g_line[g_line_length++] = static_cast<char>(byte);
  }
  return false;
}

// ---- sequence rules ---------------------------------------------------------------------------
static uint8_t g_expected_seq = 0;
static bool g_have_last = false;
static uint8_t g_last_seq = 0;
static uint8_t g_last_code = 0;
static uint16_t g_last_info = 0;

static void send_ack(uint8_t seq, uint8_t code, uint16_t info) {
  uint8_t payload[6] = {seq, code, g_expected_seq, 0, 0, 0};
  rig_put_u16(payload + 4, info);
  rig_send_frame(RIG_FRAME_ACK, payload, sizeof payload);
}

bool rig_link_accept(const RigLine& line) {
  if (line.code == RIG_CODE_CRC || line.code == RIG_CODE_OVERFLOW) {
    send_ack(line.seq, line.code, 0);
    return false;
  }
  if (line.code == RIG_CODE_OK && strcmp_P(line.verb, PSTR(RIG_VERB_HELLO)) == 0) return true;
  if (line.seq == g_expected_seq) {
    if (line.code != RIG_CODE_OK) {
      rig_link_ack(line, line.code, 0);  // a malformed line consumes its seq like any other
      return false;
    }
    return true;
  }
  if (g_have_last && line.seq == g_last_seq) {
    send_ack(g_last_seq, g_last_code, g_last_info);  // duplicate: same ACK, not executed again
    return false;
  }
  send_ack(line.seq, RIG_CODE_SEQUENCE, 0);
  return false;
}

void rig_link_ack(const RigLine& line, uint8_t code, uint16_t info) {
  g_expected_seq = static_cast<uint8_t>(line.seq + 1u);
  g_have_last = true;
  g_last_seq = line.seq;
  g_last_code = code;
  g_last_info = info;
  send_ack(line.seq, code, info);
}

bool rig_link_hello(const RigLine& line) {
  g_frame_seq = 0;
  g_expected_seq = static_cast<uint8_t>(line.seq + 1u);
  g_have_last = false;
  const int32_t host = line.argc >= 1 ? line.args[0] : -1;
  const bool compatible = line.argc == 1 && (host >> 8) == RIG_PROTOCOL_MAJOR &&
                          (host & 0xFF) <= RIG_PROTOCOL_MINOR && host >= 0 && host <= 0xFFFF;
  if (!compatible) rig_link_ack(line, RIG_CODE_VERSION, RIG_PROTOCOL_VERSION);
  return compatible;
}

void rig_send_hello(uint8_t device_kind, uint8_t fw_major, uint8_t fw_minor, uint8_t fw_patch,
                    uint16_t config_crc, const char* name) {
  uint8_t p[13 + 16];
  rig_put_u16(p, RIG_PROTOCOL_VERSION);
  p[2] = device_kind;
  p[3] = fw_major;
  p[4] = fw_minor;
  p[5] = fw_patch;
  rig_put_u16(p + 6, config_crc);
  rig_put_u32(p + 8, RIG_DEVICE_CLOCK_HZ);
  p[12] = RIG_LINK_RX_BYTES;
  uint8_t n = 0;
  while (n < 16 && name[n] != '\0') {
    p[13 + n] = static_cast<uint8_t>(name[n]);
    ++n;
  }
  rig_send_frame(RIG_FRAME_HELLO, p, static_cast<uint8_t>(13 + n));
}
