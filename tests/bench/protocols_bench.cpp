// Protocol codecs (BUILD_BENCHMARKS=ON): frames and lines per second on one core, the host's
// side of both directions. The IMU stream is 500 IMU_SAMPLE + 100 MAG_SAMPLE frames per second
// (15 300 bytes/s, protocols/README.md section 7), so frames_per_s / 600 is the host's margin.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "protocols/command_line.h"
#include "protocols/frame.h"
#include "protocols/messages.h"

namespace {

/// One second of the stream as the streamer sends it: 5 IMU samples, then a magnetometer sample.
std::vector<std::uint8_t> imu_stream(int seconds) {
  std::vector<std::uint8_t> bytes;
  std::uint16_t seq = 0;
  std::mt19937 rng(7);
  for (int i = 0; i < 500 * seconds; ++i) {
    protocols::ImuSamplePayload p;
    p.t_us = static_cast<std::uint32_t>(i * 2000);
    p.sample_index = static_cast<std::uint16_t>(i);
    for (auto& r : p.regs) r = static_cast<std::uint8_t>(rng());
    const auto f = protocols::encode_frame(protocols::make_frame(p, seq++));
    bytes.insert(bytes.end(), f.begin(), f.end());
    if (i % 5 == 4) {
      protocols::MagSamplePayload m;
      m.t_us = p.t_us + 100;
      for (auto& r : m.regs) r = static_cast<std::uint8_t>(rng());
      const auto g = protocols::encode_frame(protocols::make_frame(m, seq++));
      bytes.insert(bytes.end(), g.begin(), g.end());
    }
  }
  return bytes;
}

void BM_encode_imu_frame(benchmark::State& state) {
  protocols::ImuSamplePayload p;
  std::uint16_t seq = 0;
  for (auto _ : state) {
    p.t_us += 2000;
    auto f = protocols::encode_frame(protocols::make_frame(p, seq++));
    benchmark::DoNotOptimize(f.data());
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_encode_imu_frame);

/// The host's receive path: bytes in the chunks a serial read returns, reassembled, CRC-checked,
/// sequence-accounted and decoded into payloads. Argument: the byte-error rate in 1e-6.
void BM_decode_imu_stream(benchmark::State& state) {
  auto bytes = imu_stream(10);
  const double ber = static_cast<double>(state.range(0)) * 1e-6;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  for (auto& b : bytes)
    if (u(rng) < ber) b = static_cast<std::uint8_t>(b ^ (1u << (rng() % 8)));
  constexpr std::size_t kChunk = 64;  // what one read of the port returns at 500 kBd
  std::uint64_t frames = 0;
  std::uint64_t decoded = 0;
  for (auto _ : state) {
    protocols::FrameDecoder dec;
    for (std::size_t i = 0; i < bytes.size(); i += kChunk) {
      const auto n = std::min(kChunk, bytes.size() - i);
      for (const auto& f : dec.push(std::span<const std::uint8_t>(bytes.data() + i, n))) {
        if (f.type == RIG_FRAME_IMU_SAMPLE)
          decoded += protocols::decode_imu_sample(f).has_value();
        else
          decoded += protocols::decode_mag_sample(f).has_value();
      }
    }
    frames += dec.stats().frames;
  }
  benchmark::DoNotOptimize(decoded);
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["stream_x_real_time"] =
      benchmark::Counter(static_cast<double>(frames) / 600.0, benchmark::Counter::kIsRate);
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes.size()) * state.iterations());
}
BENCHMARK(BM_decode_imu_stream)->Arg(0)->Arg(100)->Unit(benchmark::kMillisecond);

/// The device's side of host -> device lines, as the host's codec parses them (the same grammar).
void BM_parse_line(benchmark::State& state) {
  const std::int32_t args[] = {0, 8920, 480, 60, 500};
  const std::string line = protocols::encode_line(17, "SINE", args);
  for (auto _ : state) {
    auto p = protocols::parse_line(line);
    benchmark::DoNotOptimize(p.args.data());
  }
  state.counters["lines_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_parse_line);

void BM_encode_pdata_line(benchmark::State& state) {
  std::vector<std::int16_t> samples(16);
  for (std::size_t i = 0; i < samples.size(); ++i)
    samples[i] = static_cast<std::int16_t>(100 * i - 700);
  std::int32_t index = 0;
  for (auto _ : state) {
    auto l = protocols::encode_pdata_line(3, index, samples);
    index += 16;
    benchmark::DoNotOptimize(l.data());
  }
  state.counters["lines_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_encode_pdata_line);

}  // namespace
