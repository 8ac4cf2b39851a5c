#include "rig/commands/replay.h"

#include <fmt/core.h>

#include <algorithm>
#include <iostream>
#include <memory>

#include "hikz/pipelines.h"
#include "rig/record/run_record.h"
#include "rig/replay/log_format.h"
#include "rig/replay/replay_runner.h"

namespace rig::commands {

namespace {
struct ReplayArgs {
  std::vector<std::string> inputs;
  std::string format;
  std::vector<std::string> algorithms;
  std::string out;
  bool json = false;
};

int run_replay_command(const ReplayArgs& a) {
  if (a.inputs.size() > 2) {
    std::cerr << "rig replay: error: --input is given once (the log) or twice (the log, then its "
                 "magnetometer file)\n";
    return 2;
  }
  for (const auto& name : a.algorithms) {
    const auto& known = hikz::pipeline_names();
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      std::cerr << "rig replay: error: unknown algorithm '" << name
                << "' (replay runs the navigation pipelines: " << list << ")\n";
      return 2;
    }
  }
  replay::ReplaySource src;
  try {
    if (a.format.empty()) {
      if (a.inputs.size() != 1) {
        std::cerr << "rig replay: error: without --format the input is one rig run folder (or its "
                     "imu.csv)\n";
        return 2;
      }
      src = replay::rig_run_source(a.inputs[0]);
    } else {
      const auto f = replay::load_log_format_file(a.format);
      if (!f) {
        for (const auto& d : f.errors()) std::cerr << d.to_string() << "\n";
        return 2;
      }
      src.format = f.value();
      src.input = a.inputs[0];
      if (a.inputs.size() == 2) src.mag_input = a.inputs[1];
    }
  } catch (const std::exception& e) {
    std::cerr << "rig replay: error: " << e.what() << "\n";
    return 2;
  }
  replay::ReplayOptions opt;
  opt.out_dir = a.out;
  opt.algorithms = a.algorithms;
  replay::ReplayResult r;
  try {
    r = replay::run_replay(src, opt);
  } catch (const std::exception& e) {
    std::cerr << "rig replay: error: " << e.what() << "\n";
    return 2;
  }
  if (r.input_error) {
    std::cerr << r.input_error->to_string() << "\n";
    return 2;
  }
  if (a.json) {
    std::cout << record::to_json(r.record).dump(2) << "\n";
  } else {
    const record::ReplayRecord& rp = r.record.replay.value();
    fmt::print("replay of {}: {}{}\n", src.input.string(), r.outcome,
               r.record.reason.empty() ? "" : " (" + r.record.reason + ")");
    fmt::print("  imu rows {} read, {} dropped; mag rows {} read, {} dropped\n", rp.imu_rows.read,
               rp.imu_rows.dropped, rp.mag_rows.read, rp.mag_rows.dropped);
    fmt::print("  rest window [{:.3f}, {:.3f}] s ({})\n", rp.rest_window.begin_s,
               rp.rest_window.end_s, rp.rest_window.source);
    // the scores the format's reference allows (none for a log without one)
    for (const auto& [alg, v] :
         r.record.algorithms.value_or(std::map<std::string, record::AlgorithmRecord>{})) {
      std::string line;
      for (const char* k : {"orientation_rms_deg", "closure", "closure_distance", "path_length",
                            "static_tilt_max_deg"}) {
        if (const record::MetricRecord* m = v.find(k); m && m->value)
          line += fmt::format("  {} {:.4g}{}", k, *m->value,
                              m->unit == "1" ? std::string() : " " + m->unit);
      }
      if (!line.empty()) fmt::print("  {:<10}{}\n", alg, line);
    }
    fmt::print("record: {}\n", (r.dir / "record.json").string());
  }
  return r.outcome == "PASS" ? 0 : 3;
}
}  // namespace

void add_replay_command(CLI::App& app) {
  auto args = std::make_shared<ReplayArgs>();
  auto* cmd = app.add_subcommand("replay", "run the estimators on a recorded log from any device");
  cmd->add_option(
         "--input", args->inputs,
         "the log (a second --input: its magnetometer file); a rig run folder without --format")
      ->required();
  cmd->add_option("--format", args->format, "format file describing the log (docs/replay.md)");
  cmd->add_option("--algorithms", args->algorithms, "pipelines to run (default: all)")
      ->delimiter(',');
  cmd->add_option("--out", args->out, "folder for the record and the estimate CSVs")->required();
  cmd->add_flag("--json", args->json, "print the record on standard output");
  cmd->callback([args] {
    const int rc = run_replay_command(*args);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace rig::commands
