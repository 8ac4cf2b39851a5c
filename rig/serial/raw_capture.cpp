#include "rig/serial/raw_capture.h"

#include <fcntl.h>
#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>

#include "rig/run/rig_backend.h"

namespace rig::serial {

namespace {
constexpr std::uint8_t kSync0 = 0xC5, kSync1 = 0x5A;
constexpr std::size_t kHeader = 2 + 1 + 2 + 8;  // sync, kind, len, time

std::uint32_t crc32(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

void put_le(std::vector<std::uint8_t>& v, std::uint64_t x, int n) {
  for (int i = 0; i < n; ++i) v.push_back(static_cast<std::uint8_t>(x >> (8 * i)));
}
std::uint64_t get_le(const std::uint8_t* p, int n) {
  std::uint64_t x = 0;
  for (int i = 0; i < n; ++i) x |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return x;
}
}  // namespace

namespace {
using SteadyTime = std::chrono::steady_clock::time_point;
double seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

/// One record, whole: sync, kind, length, time, payload, CRC.
void encode_record(std::vector<std::uint8_t>& r, char kind, double t,
                   std::span<const std::uint8_t> part) {
  r.push_back(kSync0);
  r.push_back(kSync1);
  r.push_back(static_cast<std::uint8_t>(kind));
  put_le(r, part.size(), 2);
  std::uint64_t bits = 0;
  std::memcpy(&bits, &t, 8);
  put_le(r, bits, 8);
  const std::size_t from = r.size() - (kHeader - 2);
  r.insert(r.end(), part.begin(), part.end());
  put_le(r, crc32(r.data() + from, r.size() - from), 4);
}
}  // namespace

RawCapture::RawCapture(const std::filesystem::path& file, const std::string& start_json,
                       RawCaptureSettings settings)
    : path_(file), s_(std::move(settings)), opened_(std::chrono::steady_clock::now()) {
  fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw RigError(
        fmt::format("{}: cannot write the raw capture: {}", file.string(), std::strerror(errno)));
  std::vector<std::uint8_t> head;
  if (::lseek(fd_, 0, SEEK_END) == 0) head.assign(kRawCaptureMagic, kRawCaptureMagic + 8);
  encode_record(
      head, 'S', 0.0,
      std::span(reinterpret_cast<const std::uint8_t*>(start_json.data()), start_json.size()));
  write_all(head);
  if (!error_.empty()) {
    ::close(fd_);
    throw RigError(fmt::format("{}: cannot write the raw capture: {}", file.string(), error_));
  }
  thread_ = std::thread([this] { writer(); });
}

RawCapture::~RawCapture() {
  {
    std::lock_guard lock(m_);
    stop_ = true;
  }
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
  if (fd_ >= 0) {
    ::fdatasync(fd_);
    ::close(fd_);
  }
}

void RawCapture::set_error(const std::string& e) {
  std::lock_guard lock(m_);
  if (error_.empty()) error_ = e;
}

std::string RawCapture::error() const {
  std::lock_guard lock(m_);
  return error_;
}

RawCaptureStats RawCapture::stats() const {
  std::lock_guard lock(m_);
  return stats_;
}

void RawCapture::write_all(const std::vector<std::uint8_t>& r) {
  std::size_t done = 0;
  while (done < r.size()) {
    const ssize_t n = ::write(fd_, r.data() + done, r.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      set_error(fmt::format("{}: write failed: {}", path_.string(), std::strerror(errno)));
      return;
    }
    done += static_cast<std::size_t>(n);
  }
}

void RawCapture::record(char kind, double t, std::span<const std::uint8_t> payload) {
  std::vector<std::uint8_t> r;
  r.reserve(kHeader + payload.size() + 4);
  std::uint64_t n = 0;
  for (std::size_t off = 0; off < payload.size() || (off == 0 && payload.empty()); off += 65535) {
    encode_record(r, kind, t,
                  payload.subspan(off, std::min<std::size_t>(65535, payload.size() - off)));
    ++n;
    if (payload.empty()) break;
  }
  const SteadyTime now = std::chrono::steady_clock::now();
  {
    std::lock_guard lock(m_);
    if (queue_.empty()) queue_since_ = now;
    if (!oldest_waiting_) oldest_waiting_ = now;
    queue_.insert(queue_.end(), r.begin(), r.end());
    queued_records_ += n;
    const std::uint64_t waiting = queue_.size() + in_flight_bytes_;
    stats_.max_backlog_bytes = std::max(stats_.max_backlog_bytes, waiting);
    const double age = seconds(now - *oldest_waiting_);
    if (age > s_.max_backlog_s && error_.empty())
      error_ = fmt::format(
          "{}: the disk has taken none of the last {:.1f} s of the raw capture ({} bytes waiting, "
          "bound {:.1f} s)",
          path_.string(), age, waiting, s_.max_backlog_s);
  }
  wake_.notify_one();
}

void RawCapture::writer() {
  std::vector<std::uint8_t> batch;
  for (;;) {
    SteadyTime batch_oldest;
    std::uint64_t records = 0;
    {
      std::unique_lock lock(m_);
      wake_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, everything written
      batch.clear();
      batch.swap(queue_);
      records = queued_records_;
      queued_records_ = 0;
      batch_oldest = *oldest_waiting_;
      in_flight_bytes_ = batch.size();
    }
    const SteadyTime begin = std::chrono::steady_clock::now();
    if (s_.write_delay_s) {
      const double d = s_.write_delay_s(seconds(begin - opened_));
      if (d > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(d));
    }
    write_all(batch);
    const SteadyTime end = std::chrono::steady_clock::now();
    if (seconds(end - last_sync_) >= 1.0) {
      ::fdatasync(fd_);  // the link's thread goes on meanwhile
      last_sync_ = end;
    }
    std::lock_guard lock(m_);
    in_flight_bytes_ = 0;
    if (queue_.empty())
      oldest_waiting_.reset();
    else
      oldest_waiting_ = queue_since_;
    stats_.records += records;
    stats_.bytes += batch.size();
    ++stats_.writes;
    stats_.max_write_s = std::max(stats_.max_write_s, seconds(end - begin));
    stats_.max_backlog_s = std::max(stats_.max_backlog_s, seconds(end - batch_oldest));
  }
}

void RawCapture::received(double t, std::span<const std::uint8_t> bytes) { record('R', t, bytes); }
void RawCapture::hello_sent(double t) { record('H', t, {}); }

CaptureContents read_raw_capture(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw RigError(fmt::format("{}: cannot read the raw capture", file.string()));
  const std::vector<std::uint8_t> d((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
  if (d.size() < 8 || std::memcmp(d.data(), kRawCaptureMagic, 8) != 0)
    throw RigError(
        fmt::format("{}:1:1: error: not a raw capture (no RIGCAP1 header)", file.string()));
  CaptureContents c;
  std::size_t i = 8;
  while (i < d.size()) {
    if (d[i] != kSync0 || i + 1 >= d.size() || d[i + 1] != kSync1) {
      if (i + 1 >= d.size()) {
        c.torn_tail_bytes += d.size() - i;
        break;
      }
      ++c.skipped_bytes, ++i;
      continue;
    }
    if (i + kHeader > d.size()) {
      c.torn_tail_bytes += d.size() - i;
      break;
    }
    const std::size_t len = get_le(&d[i + 3], 2);
    const std::size_t total = kHeader + len + 4;
    if (i + total > d.size()) {
      // Either the torn tail or a damaged length: a later sync with a whole record says which.
      bool later = false;
      for (std::size_t j = i + 2; j + kHeader + 4 <= d.size() && !later; ++j) {
        if (d[j] != kSync0 || d[j + 1] != kSync1) continue;
        const std::size_t l2 = get_le(&d[j + 3], 2);
        if (j + kHeader + l2 + 4 <= d.size() &&
            crc32(&d[j + 2], kHeader - 2 + l2) == get_le(&d[j + kHeader + l2], 4))
          later = true;
      }
      if (!later) {
        c.torn_tail_bytes += d.size() - i;
        break;
      }
      ++c.skipped_bytes, ++i;
      continue;
    }
    if (crc32(&d[i + 2], kHeader - 2 + len) != get_le(&d[i + kHeader + len], 4)) {
      ++c.skipped_bytes, ++i;
      continue;
    }
    CaptureRecord r;
    r.kind = static_cast<char>(d[i + 2]);
    const std::uint64_t bits = get_le(&d[i + 5], 8);
    std::memcpy(&r.host_time_s, &bits, 8);
    r.payload.assign(d.begin() + static_cast<std::ptrdiff_t>(i + kHeader),
                     d.begin() + static_cast<std::ptrdiff_t>(i + kHeader + len));
    c.records.push_back(std::move(r));
    i += total;
  }
  return c;
}

std::vector<CapturedFrame> captured_frames(const CaptureContents& c, protocols::FrameStats* stats) {
  protocols::FrameDecoder dec;
  std::vector<CapturedFrame> out;
  for (const auto& r : c.records) {
    if (r.kind == 'H') dec.reset_sequence();
    if (r.kind != 'R') continue;
    for (auto& f : dec.push(r.payload)) out.push_back({r.host_time_s, std::move(f)});
  }
  if (stats) *stats = dec.stats();
  return out;
}

}  // namespace rig::serial
