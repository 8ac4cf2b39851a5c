#pragma once
// Host-to-device command lines (protocols/README.md section 2) and the device's sequence rules
// (section 5). Pure: strings in, strings out. The host uses the encoder; the device-side parser
// and sequencer serve tests and fake devices, and mirror what the firmware does.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "protocols/rig_protocol.h"

namespace protocols {

/// `"<seq> <VERB> <args...> *<CRC>\n"` with the CRC of every byte before the '*'. Throws
/// std::invalid_argument when the verb is malformed, there are more than RIG_MAX_ARGS
/// arguments or the line would exceed RIG_MAX_LINE bytes.
std::string encode_line(std::uint8_t seq, std::string_view verb,
                        std::span<const std::int32_t> args = {});

/// PDATA's sample block (section 6): up to 16 int16 samples, each as 4 upper-case hex digits,
/// low byte first. It is the one argument of the grammar that is not a decimal int. Throws
/// std::invalid_argument for no samples or more than 16 (the device's parser refuses both).
std::string encode_pdata_hex(std::span<const std::int16_t> samples);
/// The samples of a PDATA block, or nullopt when it is not 4k hex digits (k <= 16).
std::optional<std::vector<std::int16_t>> decode_pdata_hex(std::string_view hex);
/// `"<seq> PDATA <index> <hex> *<CRC>\n"`.
std::string encode_pdata_line(std::uint8_t seq, std::int32_t index,
                              std::span<const std::int16_t> samples);
inline constexpr std::size_t kPdataMaxSamples = RIG_PDATA_MAX_SAMPLES;

/// The CRC text of a line body ("7 MOVE 0 16000 " -> "29B1"-like four upper-case hex digits).
std::string line_crc_hex(std::string_view body);

enum class LineStatus : std::uint8_t {
  kOk,        ///< well-formed, CRC matches
  kCrc,       ///< a '*' and four hex digits were found but the CRC does not match
  kSyntax,    ///< not a line of the grammar (bad seq, verb, argument, no CRC field)
  kOverflow,  ///< longer than RIG_MAX_LINE
};

struct ParsedLine {
  LineStatus status = LineStatus::kSyntax;
  /// The seq as read (meaningful when status is kOk; may be garbage after a CRC error).
  std::optional<std::uint8_t> seq;
  std::string verb;
  std::vector<std::int32_t> args;
  /// PDATA only: its samples (the last token, hex).
  std::vector<std::int16_t> pdata;
};

/// Parses one line as the device does. `line` may end with "\n" or "\r\n" or neither.
ParsedLine parse_line(std::string_view line);

/// What the device does with a parsed line (section 5): execute it, send the previous ACK again
/// (a retransmission of the last executed line), or reply with an error code.
enum class LineDisposition : std::uint8_t { kExecute, kRepeatAck, kReject };

struct SequencerDecision {
  LineDisposition disposition = LineDisposition::kReject;
  std::uint8_t code = RIG_CODE_OK;     ///< the ACK code when rejected
  std::uint8_t next_expected_seq = 0;  ///< what the ACK carries
};

/// The device's sequence state: the expected seq and the last executed one with its ACK.
class DeviceSequencer {
 public:
  /// Applies the rules of section 5 to a parsed line and advances the state when executed.
  /// HELLO is always executed and resets the expected seq to seq + 1.
  SequencerDecision on_line(const ParsedLine& line);
  std::uint8_t expected() const { return expected_; }
  /// The ACK code and info of the last executed line, to repeat it (set by the device).
  void remember_ack(std::uint8_t code, std::uint16_t info) { last_code_ = code, last_info_ = info; }
  std::uint8_t last_code() const { return last_code_; }
  std::uint16_t last_info() const { return last_info_; }
  std::optional<std::uint8_t> last_executed() const { return last_executed_; }

 private:
  std::uint8_t expected_ = 0;
  std::optional<std::uint8_t> last_executed_;
  std::uint8_t last_code_ = RIG_CODE_OK;
  std::uint16_t last_info_ = 0;
};

/// The name of a code of RIG_CODES ("SOFT_LIMIT"), or "code N" for an unknown value.
std::string code_name(std::uint8_t code);
/// The name of a frame type, event or state, or a number for an unknown value.
std::string frame_type_name(std::uint8_t type);
std::string event_name(std::uint8_t event);

}  // namespace protocols
