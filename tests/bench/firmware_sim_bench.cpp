// The firmware emulator's speed (BUILD_BENCHMARKS=ON, needs the firmware ELFs and libsimavr):
// emulated seconds per wall second of rig-firmware-sim's core, both ATmega328Ps in lock-step,
// unpaced. Issue 7's target is "at least real time": the product paces the emulator to the wall
// clock, so this is the headroom it has for that.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "protocols/command_line.h"
#include "rig/emulator/firmware_sim.h"
#include "rig/scenario/scenario_loader.h"

namespace {

const rig::scenario::Scenario& shaker_scenario() {
  static const rig::scenario::Scenario sc = [] {
    auto r = rig::scenario::load_scenario_file(std::filesystem::path(RIG_SOURCE_DIR) /
                                               "scenarios/thesis/shaker_8_92hz.yaml");
    if (!r) throw std::runtime_error(r.errors().front().to_string());
    return r.value();
  }();
  return sc;
}

void send_line(rig::emulator::AvrDevice& d, std::uint8_t seq, std::string_view verb,
               std::vector<std::int32_t> args) {
  const std::string l = protocols::encode_line(seq, verb, args);
  d.uart_send(reinterpret_cast<const std::uint8_t*>(l.data()), l.size());
}

enum class Load { kIdle, kStreaming, kStreamingAndShaking };

/// Runs the two firmwares for 2 emulated seconds per iteration under `load`.
void BM_firmware_sim(benchmark::State& state, Load load) {
  rig::emulator::FirmwareSimOptions o;
  o.table_elf = RIG_FIRMWARE_DIR "/table_controller.elf";
  o.imu_elf = RIG_FIRMWARE_DIR "/imu_streamer.elf";
  o.pace = false;
  rig::emulator::FirmwareSim sim(shaker_scenario(), o);
  std::uint64_t bytes_out = 0;
  sim.table()->on_uart_byte([&](std::uint64_t, std::uint8_t) { ++bytes_out; });
  sim.imu()->on_uart_byte([&](std::uint64_t, std::uint8_t) { ++bytes_out; });
  const std::int32_t version = (RIG_PROTOCOL_MAJOR << 8) | RIG_PROTOCOL_MINOR;
  sim.run_until(0.05);  // boot
  if (load != Load::kIdle) {
    send_line(*sim.imu(), 0, "HELLO", {version});
    send_line(*sim.imu(), 1, "IMUCFG", {0, 0, 3, 1});
    send_line(*sim.imu(), 2, "MAGCFG", {6, 16});
    send_line(*sim.imu(), 3, "STREAM", {1});
  }
  if (load == Load::kStreamingAndShaking) {
    // 8.92 Hz, 480 microsteps (6 mm at 80 steps/mm): 26 900 steps/s at the peak.
    send_line(*sim.table(), 0, "HELLO", {version});
    send_line(*sim.table(), 1, "CONFIG", {0, -100000, 100000, 40000, 4000000, 0});
    send_line(*sim.table(), 2, "ENABLE", {1});
    send_line(*sim.table(), 3, "SINE", {0, 8920, 480, 100000, 500});
  }
  sim.run_until(0.2);
  double emulated = 0;
  for (auto _ : state) {
    const double t0 = sim.time_s();
    for (double t = t0 + 0.1; t <= t0 + 2.0 + 1e-9; t += 0.1) {
      const std::uint8_t heartbeat = RIG_RT_HEARTBEAT;
      sim.table()->uart_send(&heartbeat, 1);
      sim.imu()->uart_send(&heartbeat, 1);
      if (!sim.run_until(t)) state.SkipWithError("a firmware stopped");
    }
    emulated += sim.time_s() - t0;
  }
  if (load != Load::kIdle && bytes_out < 1000)
    state.SkipWithError("the IMU streamer sent nothing: the set-up lines were refused");
  if (load == Load::kStreamingAndShaking && sim.physics().steps(0) == 0 && sim.step_edges().empty())
    state.SkipWithError("the table never stepped");
  state.counters["emulated_s_per_s"] = benchmark::Counter(emulated, benchmark::Counter::kIsRate);
  state.counters["uart_bytes_per_emulated_s"] = static_cast<double>(bytes_out) / sim.time_s();
}
BENCHMARK_CAPTURE(BM_firmware_sim, idle, Load::kIdle)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_firmware_sim, streaming, Load::kStreaming)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK_CAPTURE(BM_firmware_sim, streaming_shaking_8_92hz, Load::kStreamingAndShaking)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace
