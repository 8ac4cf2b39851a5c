// rig-firmware-sim: the table controller and IMU streamer firmwares in simavr, each UART0 on
// its own pseudo-terminal, for the `firmware-sim` rig. Prints one JSON line with the two ports,
// then runs until SIGTERM/SIGINT or the end of its standard input. docs/emulator.md.
#include <poll.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "rig/emulator/fault_injector.h"
#include "rig/emulator/firmware_sim.h"
#include "rig/emulator/pty_bridge.h"
#include "rig/scenario/scenario_loader.h"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

/// True once standard input has reached its end (the parent closed the pipe or exited).
bool stdin_closed() {
  pollfd p{STDIN_FILENO, POLLIN, 0};
  if (poll(&p, 1, 0) <= 0) return false;
  if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) return true;
  char buf[256];
  return read(STDIN_FILENO, buf, sizeof buf) == 0;  // other input is ignored
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Runs the rig's two Arduino firmwares in simavr, bridged to pseudo-terminals"};
  rig::emulator::FirmwareSimOptions o;
  std::string scenario_file;
  bool watch_stdin = true;
  std::vector<std::string> fault_texts;
  std::string fault_log;
  app.add_option("--table-elf", o.table_elf, "table controller firmware (ELF)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--imu-elf", o.imu_elf, "IMU streamer firmware (ELF)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--scenario", scenario_file, "scenario YAML: mechanics, sensor model, site")
      ->required();
  app.add_option("--seed", o.seed, "seed of the sensor model's errors")->required();
  app.add_option("--truth-out", o.truth_out,
                 "CSV of the IMU's physical motion (t in the table's microseconds)");
  app.add_option("--truth-rate-hz", o.truth_rate_hz, "rows per second of the truth file")
      ->capture_default_str();
  app.add_option("--imu-clock-ppm", o.imu_clock_ppm, "crystal error of the IMU streamer, ppm")
      ->capture_default_str();
  app.add_option("--table-clock-ppm", o.table_clock_ppm,
                 "crystal error of the table controller, ppm")
      ->capture_default_str();
  app.add_option("--quantum-cycles", o.quantum_cycles, "lock-step quantum, cycles")
      ->capture_default_str()
      ->check(CLI::Range(16, 160000));
  app.add_option("--linear-steps-per-m", o.geometry.linear_steps_per_m,
                 "linear table microsteps per metre")
      ->capture_default_str();
  app.add_option("--rotary-steps-per-rev", o.geometry.rotary_steps_per_rev,
                 "rotary plate microsteps per turn")
      ->capture_default_str();
  app.add_option("--carriage-bandwidth-hz", o.geometry.carriage_bandwidth_hz,
                 "linear/rotary carriage response to the steps, Hz")
      ->capture_default_str();
  app.add_flag("!--no-stdin-watch", watch_stdin, "keep running when standard input ends");
  app.add_flag("!--no-pacing", o.pace, "run as fast as possible (faster than real time)");
  app.add_option("--fault", fault_texts,
                 "a fault to inject: KIND,key=value,... (docs/emulator.md); repeatable");
  app.add_option(
      "--fault-log", fault_log,
      "JSON lines: each fault's begin and end, with the table's clock; counters at the end");
  CLI11_PARSE(app, argc, argv);

  std::vector<rig::scenario::FaultSpec> faults;
  for (const auto& t : fault_texts) {
    auto f = rig::scenario::parse_fault(t);
    if (auto* msg = std::get_if<std::string>(&f)) {
      std::cerr << "rig-firmware-sim: --fault: " << *msg << '\n';
      return 2;
    }
    const auto& spec = std::get<rig::scenario::FaultSpec>(f);
    if (spec.kind == rig::scenario::FaultKind::kDisk) {
      std::cerr << "rig-firmware-sim: --fault: " << t
                << ": a disk fault is the host's (rig run --fault), not the emulator's\n";
      return 2;
    }
    if (spec.kind == rig::scenario::FaultKind::kClock) {
      // A crystal error is a property of the device: it replaces the ppm option.
      (spec.device == rig::scenario::FaultDevice::kTable ? o.table_clock_ppm : o.imu_clock_ppm) =
          spec.ppm;
      if (spec.device == rig::scenario::FaultDevice::kTable)
        o.table_jitter_ppm = spec.jitter_ppm;
      else
        o.imu_jitter_ppm = spec.jitter_ppm;
      o.jitter_seed = spec.seed;
    }
    faults.push_back(spec);
  }

  auto loaded = rig::scenario::load_scenario_file(scenario_file);
  if (!loaded) {
    for (const auto& d : loaded.errors()) std::cerr << d.to_string() << '\n';
    return 2;
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  try {
    rig::emulator::FirmwareSim sim(loaded.value(), o);
    rig::emulator::PtyBridge table_port, imu_port;
    table_port.connect(*sim.table());
    imu_port.connect(*sim.imu());
    rig::emulator::FaultInjector injector(
        sim, table_port, imu_port, faults, fault_log,
        [](const std::string& line) { std::cout << line << std::endl; });
    std::uint64_t quanta = 0;
    sim.on_quantum([&] {
      injector.on_quantum();
      // Every 4 quanta (250 us, 12.5 byte times at 500000 baud): the device's queue and the
      // UART's 64-byte FIFO hold far more, and the syscalls cost less than per quantum.
      if (++quanta % 4 == 0) {
        table_port.pump();
        imu_port.pump();
      }
      if (quanta % 160 == 0 && watch_stdin && stdin_closed()) g_stop = 1;  // every 10 ms
    });
    std::cout
        << nlohmann::json{{"table_port", table_port.port()}, {"imu_port", imu_port.port()}}.dump()
        << std::endl;
    while (!g_stop) {
      if (!sim.run_quantum()) {
        std::cerr << "rig-firmware-sim: a firmware stopped (sleep with interrupts off, or a crash) "
                     "at t = "
                  << sim.time_s() << " s\n";
        return 3;
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "rig-firmware-sim: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
