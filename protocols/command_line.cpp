#include "protocols/command_line.h"

#include <charconv>
#include <stdexcept>

#include "protocols/crc16.h"

namespace protocols {

namespace {
bool is_upper(char c) { return c >= 'A' && c <= 'Z'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

std::uint16_t crc_of(std::string_view s) {
  return crc16_ccitt({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()});
}

std::optional<int> hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return std::nullopt;  // lower case is not the grammar's HEXDIG as the host writes it
}

/// Splits on single spaces; an empty token (two spaces) is a syntax error.
std::optional<std::vector<std::string_view>> tokens(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t pos = 0;
  while (pos < s.size()) {
    const std::size_t sp = s.find(' ', pos);
    const std::size_t end = sp == std::string_view::npos ? s.size() : sp;
    if (end == pos) return std::nullopt;
    out.push_back(s.substr(pos, end - pos));
    if (sp == std::string_view::npos) break;
    pos = sp + 1;
  }
  return out;
}
}  // namespace

std::string line_crc_hex(std::string_view body) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  const std::uint16_t crc = crc_of(body);
  return {kHex[(crc >> 12) & 0xF], kHex[(crc >> 8) & 0xF], kHex[(crc >> 4) & 0xF], kHex[crc & 0xF]};
}

std::string encode_pdata_hex(std::span<const std::int16_t> samples) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  // An empty block would write "PDATA <index>  *CRC", which the device rejects as SYNTAX.
  if (samples.empty() || samples.size() > kPdataMaxSamples)
    throw std::invalid_argument("PDATA carries 1 to 16 samples");
  std::string out;
  for (std::int16_t v : samples) {
    const auto u = static_cast<std::uint16_t>(v);
    const auto lo = static_cast<std::uint8_t>(u & 0xFF), hi = static_cast<std::uint8_t>(u >> 8);
    out += {kHex[lo >> 4], kHex[lo & 0xF], kHex[hi >> 4], kHex[hi & 0xF]};
  }
  return out;
}

std::optional<std::vector<std::int16_t>> decode_pdata_hex(std::string_view hex) {
  if (hex.empty() || hex.size() % 4 != 0 || hex.size() > 4 * kPdataMaxSamples) return std::nullopt;
  std::vector<std::int16_t> out;
  for (std::size_t i = 0; i < hex.size(); i += 4) {
    int d[4];
    for (int k = 0; k < 4; ++k) {
      const auto v = hex_value(hex[i + static_cast<std::size_t>(k)]);
      if (!v) return std::nullopt;
      d[k] = *v;
    }
    const auto lo = static_cast<std::uint16_t>(d[0] << 4 | d[1]),
               hi = static_cast<std::uint16_t>(d[2] << 4 | d[3]);
    out.push_back(static_cast<std::int16_t>(static_cast<std::uint16_t>(hi << 8 | lo)));
  }
  return out;
}

std::string encode_pdata_line(std::uint8_t seq, std::int32_t index,
                              std::span<const std::int16_t> samples) {
  const std::string body = std::to_string(seq) + " PDATA " + std::to_string(index) + " " +
                           encode_pdata_hex(samples) + " ";
  return body + "*" + line_crc_hex(body) + "\n";
}

std::string encode_line(std::uint8_t seq, std::string_view verb,
                        std::span<const std::int32_t> args) {
  if (verb.empty() || !is_upper(verb.front()))
    throw std::invalid_argument("verb must start with an upper-case letter");
  for (char c : verb)
    if (!is_upper(c) && !is_digit(c))
      throw std::invalid_argument("verb '" + std::string(verb) +
                                  "' has a character outside A-Z 0-9");
  if (args.size() > RIG_MAX_ARGS)
    throw std::invalid_argument("more than RIG_MAX_ARGS arguments for " + std::string(verb));
  std::string body = std::to_string(seq) + " " + std::string(verb) + " ";
  for (std::int32_t a : args) body += std::to_string(a) + " ";
  std::string line = body + "*" + line_crc_hex(body) + "\n";
  if (line.size() > RIG_MAX_LINE)
    throw std::invalid_argument("line for " + std::string(verb) + " is " +
                                std::to_string(line.size()) + " bytes, more than RIG_MAX_LINE");
  return line;
}

ParsedLine parse_line(std::string_view line) {
  ParsedLine out;
  if (line.size() > RIG_MAX_LINE) {
    out.status = LineStatus::kOverflow;
    return out;
  }
  if (!line.empty() && line.back() == '\n') line.remove_suffix(1);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  const std::size_t star = line.rfind('*');
  if (star == std::string_view::npos || line.size() != star + 5 || star == 0 ||
      line[star - 1] != ' ')
    return out;
  std::uint16_t got = 0;
  for (std::size_t i = star + 1; i < line.size(); ++i) {
    const auto v = hex_value(line[i]);
    if (!v) return out;
    got = static_cast<std::uint16_t>((got << 4) | *v);
  }
  const std::string_view body = line.substr(0, star);
  // The seq is read before the CRC verdict so that a CRC reply can still name it if it parses.
  const auto toks = tokens(body.substr(0, body.size() - 1));
  auto parse_seq = [&]() -> std::optional<std::uint8_t> {
    if (!toks || toks->empty()) return std::nullopt;
    const auto t = toks->front();
    if (t.empty() || t.size() > 3) return std::nullopt;
    for (char c : t)
      if (!is_digit(c)) return std::nullopt;
    int v = 0;
    std::from_chars(t.data(), t.data() + t.size(), v);
    if (v > 255) return std::nullopt;
    return static_cast<std::uint8_t>(v);
  };
  out.seq = parse_seq();
  if (crc_of(body) != got) {
    out.status = LineStatus::kCrc;
    return out;
  }
  if (!out.seq || toks->size() < 2 || toks->size() > 2 + RIG_MAX_ARGS) return out;
  const auto verb = (*toks)[1];
  if (!is_upper(verb.front())) return out;
  for (char c : verb)
    if (!is_upper(c) && !is_digit(c)) return out;
  out.verb = std::string(verb);
  std::size_t n_int = toks->size();
  if (out.verb == "PDATA") {
    if (toks->size() != 4) return out;
    const auto samples = decode_pdata_hex((*toks)[3]);
    if (!samples) return out;
    out.pdata = *samples;
    n_int = 3;
  }
  for (std::size_t i = 2; i < n_int; ++i) {
    const auto t = (*toks)[i];
    const std::size_t digits = t.size() - (t.front() == '-' ? 1 : 0);
    if (digits == 0 || digits > 10) return out;
    std::int64_t v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec != std::errc() || r.ptr != t.data() + t.size() || v < INT32_MIN || v > INT32_MAX)
      return out;
    out.args.push_back(static_cast<std::int32_t>(v));
  }
  out.status = LineStatus::kOk;
  return out;
}

SequencerDecision DeviceSequencer::on_line(const ParsedLine& line) {
  SequencerDecision d;
  switch (line.status) {
    case LineStatus::kCrc:
      d.code = RIG_CODE_CRC;
      break;
    case LineStatus::kOverflow:
      d.code = RIG_CODE_OVERFLOW;
      break;
    case LineStatus::kSyntax:
      d.code = RIG_CODE_SYNTAX;
      break;
    case LineStatus::kOk:
      break;
  }
  if (line.status != LineStatus::kOk) {
    d.next_expected_seq = expected_;
    return d;
  }
  const std::uint8_t seq = *line.seq;
  if (line.verb == "HELLO" || seq == expected_) {
    d.disposition = LineDisposition::kExecute;
    last_executed_ = seq;
    expected_ = static_cast<std::uint8_t>(seq + 1);
  } else if (last_executed_ && seq == *last_executed_) {
    d.disposition = LineDisposition::kRepeatAck;
    d.code = last_code_;
  } else {
    d.code = RIG_CODE_SEQUENCE;
  }
  d.next_expected_seq = expected_;
  return d;
}

std::string code_name(std::uint8_t code) {
#define RIG_NAME_CASE_(value, name, text) \
  case value:                             \
    return #name;
  switch (code) { RIG_CODES(RIG_NAME_CASE_) default : break; }
  return "code " + std::to_string(code);
}
std::string frame_type_name(std::uint8_t type) {
  switch (type) { RIG_FRAME_TYPES(RIG_NAME_CASE_) default : break; }
  return "type 0x" + std::to_string(type);
}
std::string event_name(std::uint8_t event) {
  switch (event) { RIG_EVENTS(RIG_NAME_CASE_) default : break; }
#undef RIG_NAME_CASE_
  return "event " + std::to_string(event);
}

}  // namespace protocols
