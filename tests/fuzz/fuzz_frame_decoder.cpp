// Device-to-host bytes as the host decodes them (protocols/frame.h, protocols/messages.h): the
// input is split into chunks of fuzzed sizes (a serial read returns any number of bytes) and fed
// to the streaming FrameDecoder; every frame it delivers goes through every payload decoder.
// Properties: the frames do not depend on how the stream was chunked; every byte is accounted
// for; a delivered frame re-encodes and decodes to itself; a decoded payload re-encodes and
// decodes to itself.
#include <fuzzer/FuzzedDataProvider.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "protocols/command_line.h"
#include "protocols/frame.h"
#include "protocols/messages.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

template <typename Decode>
void round_trip(const protocols::Frame& f, Decode decode) {
  const auto p = decode(f);
  if (!p) return;
  const protocols::Frame again = protocols::make_frame(*p, f.seq);
  RIG_FUZZ_CHECK(again.type == f.type);
  RIG_FUZZ_CHECK(decode(again) == p);
}

void check_payloads(const protocols::Frame& f) {
  RIG_FUZZ_CHECK(f.payload.size() <= RIG_FRAME_MAX_PAYLOAD);
  round_trip(f, protocols::decode_hello);
  round_trip(f, protocols::decode_ack);
  round_trip(f, protocols::decode_status);
  round_trip(f, protocols::decode_event);
  round_trip(f, protocols::decode_clock);
  round_trip(f, protocols::decode_imu_sample);
  round_trip(f, protocols::decode_mag_sample);
  round_trip(f, protocols::decode_imu_config);
  // The names used in error messages never fail.
  (void)protocols::frame_type_name(f.type);
  if (!f.payload.empty())
    (void)protocols::code_name(f.payload.front()), (void)protocols::event_name(f.payload.front());
  // The frame itself survives the wire.
  protocols::FrameDecoder fresh;
  const auto bytes = protocols::encode_frame(f);
  const auto back = fresh.push(bytes);
  RIG_FUZZ_CHECK(back.size() == 1 && back.front() == f);
}

}  // namespace

RIG_FUZZ_TARGET(frame_decoder) {
  FuzzedDataProvider in(data, size);
  const bool expect_zero = in.ConsumeBool();  // after a HELLO: the first SEQ is known
  std::vector<std::uint8_t> chunk_sizes;
  const std::size_t n_sizes = in.ConsumeIntegralInRange<std::size_t>(0, 16);
  for (std::size_t i = 0; i < n_sizes; ++i)
    chunk_sizes.push_back(in.ConsumeIntegralInRange<std::uint8_t>(1, 80));
  const std::vector<std::uint8_t> stream = in.ConsumeRemainingBytes<std::uint8_t>();

  protocols::FrameDecoder whole, chunked;
  if (expect_zero) whole.expect_sequence(0), chunked.expect_sequence(0);
  const std::vector<protocols::Frame> all = whole.push(stream);

  std::vector<protocols::Frame> pieces;
  std::size_t pos = 0, k = 0;
  while (pos < stream.size()) {
    const std::size_t n = chunk_sizes.empty() ? 1 : chunk_sizes[k++ % chunk_sizes.size()];
    const std::size_t take = std::min(n, stream.size() - pos);
    for (auto& f : chunked.push(std::span(stream).subspan(pos, take)))
      pieces.push_back(std::move(f));
    pos += take;
  }
  RIG_FUZZ_CHECK(all == pieces);
  const protocols::FrameStats& a = whole.stats();
  const protocols::FrameStats& b = chunked.stats();
  RIG_FUZZ_CHECK(a.frames == b.frames && a.crc_errors == b.crc_errors &&
                 a.bad_length == b.bad_length && a.skipped_bytes == b.skipped_bytes &&
                 a.lost == b.lost && a.duplicates == b.duplicates);
  RIG_FUZZ_CHECK(a.frames == all.size());
  RIG_FUZZ_CHECK(a.bytes == stream.size());
  std::uint64_t framed = 0;
  for (const auto& f : all) framed += f.payload.size() + RIG_FRAME_OVERHEAD;
  // Skipped bytes, the 0xA5 dropped at each bad candidate and the delivered frames are disjoint.
  RIG_FUZZ_CHECK(a.skipped_bytes + a.crc_errors + a.bad_length + framed <= a.bytes);
  if (!all.empty()) RIG_FUZZ_CHECK(whole.last_frame() && *whole.last_frame() == all.back());
  for (const auto& f : all) check_payloads(f);
  return 0;
}
