// Host-to-device command lines as the device parses them (protocols/command_line.h): any bytes,
// split at '\n' as the firmware's receive buffer does, go through parse_line and the device's
// sequencer. Properties: a line the parser accepts re-encodes to a line that parses to the same
// command (the host's encoder and the device's parser agree), and a PDATA block's samples
// round-trip through the hex encoder.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "protocols/command_line.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

void check_line(std::string_view line, protocols::DeviceSequencer& seq) {
  const protocols::ParsedLine p = protocols::parse_line(line);
  const protocols::SequencerDecision d = seq.on_line(p);
  if (p.status != protocols::LineStatus::kOk) {
    RIG_FUZZ_CHECK(d.disposition == protocols::LineDisposition::kReject);
    return;
  }
  RIG_FUZZ_CHECK(p.seq.has_value());
  RIG_FUZZ_CHECK(p.args.size() <= RIG_MAX_ARGS);
  // The canonical text of the command: what the host would have sent for it.
  const std::string again = p.verb == "PDATA"
                                ? protocols::encode_pdata_line(*p.seq, p.args.at(0), p.pdata)
                                : protocols::encode_line(*p.seq, p.verb, p.args);
  RIG_FUZZ_CHECK(again.size() <= line.size() + 2);  // never longer than what was read (+ "\r\n")
  const protocols::ParsedLine q = protocols::parse_line(again);
  RIG_FUZZ_CHECK(q.status == protocols::LineStatus::kOk);
  RIG_FUZZ_CHECK(q.seq == p.seq && q.verb == p.verb && q.args == p.args && q.pdata == p.pdata);
}

}  // namespace

RIG_FUZZ_TARGET(command_line) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  protocols::DeviceSequencer seq;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::size_t end = nl == std::string_view::npos ? text.size() : nl + 1;
    check_line(text.substr(pos, end - pos), seq);
    pos = end;
  }
  // The PDATA sample block on its own.
  if (const auto samples = protocols::decode_pdata_hex(text)) {
    RIG_FUZZ_CHECK(samples->size() <= protocols::kPdataMaxSamples);
    RIG_FUZZ_CHECK(protocols::decode_pdata_hex(protocols::encode_pdata_hex(*samples)) == samples);
  }
  return 0;
}
