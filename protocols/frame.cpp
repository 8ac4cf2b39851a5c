#include "protocols/frame.h"

#include <stdexcept>

#include "protocols/crc16.h"

namespace protocols {

std::vector<std::uint8_t> encode_frame(std::uint8_t type, std::uint16_t seq,
                                       std::span<const std::uint8_t> payload) {
  if (payload.size() > RIG_FRAME_MAX_PAYLOAD)
    throw std::invalid_argument("frame payload longer than RIG_FRAME_MAX_PAYLOAD");
  std::vector<std::uint8_t> out;
  out.reserve(payload.size() + RIG_FRAME_OVERHEAD);
  out.push_back(RIG_FRAME_SYNC);
  out.push_back(static_cast<std::uint8_t>(payload.size()));
  out.push_back(type);
  out.push_back(static_cast<std::uint8_t>(seq & 0xFF));
  out.push_back(static_cast<std::uint8_t>(seq >> 8));
  out.insert(out.end(), payload.begin(), payload.end());
  const std::uint16_t crc = crc16_ccitt(std::span(out).subspan(1));
  out.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  out.push_back(static_cast<std::uint8_t>(crc >> 8));
  return out;
}

SeqVerdict classify_seq(std::uint16_t expected, std::uint16_t got) {
  const auto ahead = static_cast<std::uint16_t>(got - expected);
  if (ahead == 0) return SeqVerdict::kNext;
  if (ahead < 0x8000u) return SeqVerdict::kGap;
  return SeqVerdict::kDuplicate;
}

std::optional<Frame> FrameDecoder::try_take() {
  for (;;) {
    // Hunt for the sync byte.
    while (start_ < buf_.size() && buf_[start_] != RIG_FRAME_SYNC) {
      ++start_;
      ++stats_.skipped_bytes;
    }
    if (buf_.size() - start_ < 2) return std::nullopt;
    const std::size_t len = buf_[start_ + 1];
    if (len > RIG_FRAME_MAX_PAYLOAD) {
      ++stats_.bad_length;
      ++start_;  // drop this 0xA5 only
      continue;
    }
    const std::size_t total = len + RIG_FRAME_OVERHEAD;
    if (buf_.size() - start_ < total) return std::nullopt;
    const std::span<const std::uint8_t> f(buf_.data() + start_, total);
    const std::uint16_t want = crc16_ccitt(f.subspan(1, total - 3));
    const std::uint16_t got = static_cast<std::uint16_t>(f[total - 2] | (f[total - 1] << 8));
    if (want != got) {
      ++stats_.crc_errors;
      ++start_;  // resync from the next byte: a frame hidden behind this one is not lost
      continue;
    }
    Frame out;
    out.type = f[2];
    out.seq = static_cast<std::uint16_t>(f[3] | (f[4] << 8));
    out.payload.assign(f.begin() + 5, f.begin() + 5 + static_cast<std::ptrdiff_t>(len));
    start_ += total;
    if (expected_seq_) {
      switch (classify_seq(*expected_seq_, out.seq)) {
        case SeqVerdict::kNext:
          break;
        case SeqVerdict::kGap:
          stats_.lost += static_cast<std::uint16_t>(out.seq - *expected_seq_);
          break;
        case SeqVerdict::kDuplicate:
          ++stats_.duplicates;
          if (repeated_ == RepeatedSeq::kDrop) continue;
          break;
      }
    }
    expected_seq_ = static_cast<std::uint16_t>(out.seq + 1);
    ++stats_.frames;
    return out;
  }
}

std::vector<Frame> FrameDecoder::push(std::span<const std::uint8_t> bytes) {
  stats_.bytes += bytes.size();
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
  std::vector<Frame> out;
  while (auto f = try_take()) out.push_back(std::move(*f));
  if (start_ > 0) {
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  if (!out.empty()) last_ = out.back();
  return out;
}

}  // namespace protocols
