#include "rig/commands/run.h"

#include <fmt/core.h>

#include <iostream>
#include <memory>

#include "rig/run/scenario_runner.h"
#include "rig/scenario/scenario_loader.h"
#include "rig/serial/firmware_sim_rig.h"
#include "rig/serial/serial_rig.h"
#include "rig/sim/sim_rig.h"

namespace rig::commands {

namespace {
struct RunArgs {
  std::string file;
  std::string rig = "sim";
  std::string results = "results";
  int repetition = 0;
  bool json = false;
  std::string table_port, imu_port, rig_config;
};

std::unique_ptr<RigBackend> make_rig(const RunArgs& a) {
  if (a.rig == "sim") return std::make_unique<sim::SimRig>();
  if (a.rig == "serial") {
    serial::SerialRigOptions o;
    o.table_port = a.table_port;
    o.imu_port = a.imu_port;
    o.rig_config = a.rig_config;
    return std::make_unique<serial::SerialRig>(o);
  }
  if (a.rig == "firmware-sim") {
    serial::FirmwareSimOptions o;
    o.rig_config = a.rig_config;
    return std::make_unique<serial::FirmwareSimRig>(o);
  }
  throw CLI::ValidationError("--rig", "unknown rig '" + a.rig + "' (known: sim, firmware-sim, serial)");
}

int run(const RunArgs& a) {
  const auto loaded = scenario::load_scenario_file(a.file);
  if (!loaded) {
    for (const auto& d : loaded.errors()) std::cerr << d.to_string() << "\n";
    return 2;
  }
  auto rig = make_rig(a);
  run::RunOptions opt;
  opt.results_dir = a.results;
  const run::RunResult r = run::run_scenario(loaded.value(), *rig, a.repetition, opt);
  if (a.json) {
    std::cout << r.record.dump(2) << "\n";
  } else {
    fmt::print("{}: {}{}\n", loaded.value().name, r.outcome,
               r.record.value("reason", std::string()).empty() ? "" : " (" + r.record["reason"].get<std::string>() + ")");
    const auto algorithms = r.record.value("algorithms", nlohmann::json::object());
    for (const auto& [alg, v] : algorithms.items()) {
      const auto& m = v["metrics"];
      std::string line = fmt::format("  {:<10} {:<5}", alg, v["outcome"].get<std::string>());
      for (const char* k : {"final_position_error", "final_yaw_error", "dominant_frequency_error_1", "peak_to_peak_error_1"}) {
        if (m.contains(k) && m[k]["value"].is_number())
          line += fmt::format("  {} {:.4g} {}", k, m[k]["value"].get<double>(), m[k]["unit"].get<std::string>());
      }
      fmt::print("{}\n", line);
    }
    fmt::print("record: {}\n", (r.dir / "record.json").string());
  }
  if (r.outcome == "PASS") return 0;
  if (r.outcome == "FAIL") return 1;
  return 3;
}
}  // namespace

void add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  auto* cmd = app.add_subcommand("run", "run one scenario on a rig and score it");
  cmd->add_option("file", args->file, "scenario YAML")->required();
  cmd->add_option("--rig", args->rig, "sim, firmware-sim or serial (docs/serial.md)")->capture_default_str();
  cmd->add_option("--table-port", args->table_port, "serial rig: table controller port, a path or a USB serial number");
  cmd->add_option("--imu-port", args->imu_port, "serial rig: IMU streamer port, a path or a USB serial number");
  cmd->add_option("--rig-config", args->rig_config, "rig config YAML: ports and axis mechanics (docs/serial.md)");
  cmd->add_option("--results", args->results, "folder of run folders")->capture_default_str();
  cmd->add_option("--repetition", args->repetition, "repetition index: seed = scenario seed + K");
  cmd->add_flag("--json", args->json, "print the run record on standard output");
  cmd->callback([args] {
    const int rc = run(*args);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace rig::commands
