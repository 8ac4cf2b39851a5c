#include "rig/commands/run.h"

#include <fmt/core.h>

#include <csignal>
#include <iostream>
#include <memory>

#include "rig/commands/rig_options.h"
#include "rig/record/run_record.h"
#include "rig/results/results_db.h"
#include "rig/rigs/rig_factory.h"
#include "rig/run/stop_request.h"
#include "rig/runner/scenario_runner.h"
#include "rig/scenario/scenario_loader.h"

namespace rig::commands {

namespace {
struct RunArgs {
  std::string file;
  rigs::RigOptions rig;  ///< --rig and how to reach it (rig/commands/rig_options.h)
  std::string results = "results";
  int repetition = 0;
  bool json = false;
  std::string db;  ///< empty: RESULTS/results.sqlite
  bool no_db = false;
};

std::unique_ptr<RigBackend> make_rig(const RunArgs& a) {
  rigs::RigOptions o = a.rig;
  o.ask_at_terminal = !a.json;  // a JSON run is a script's: it never waits on a prompt
  try {
    return rigs::make_rig(o);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("--rig", e.what());
  }
}

/// The run's folder is the record; the database is an index of it, so a database that cannot be
/// written is a warning, not a lost run.
void store_in_db(const RunArgs& a, const runner::RunResult& r) {
  if (a.no_db || r.dir.empty()) return;
  const std::filesystem::path db = a.db.empty()
                                       ? std::filesystem::path(a.results) / "results.sqlite"
                                       : std::filesystem::path(a.db);
  try {
    results::ResultsDb(db).insert_run(r.record, std::filesystem::absolute(r.dir));
  } catch (const std::exception& e) {
    std::cerr << "rig run: warning: results database " << db.string() << ": " << e.what() << "\n";
  }
}

int run(const RunArgs& a) {
  const auto loaded = scenario::load_scenario_file(a.file);
  if (!loaded) {
    for (const auto& d : loaded.errors()) std::cerr << d.to_string() << "\n";
    return 2;
  }
  auto rig = make_rig(a);
  if (!loaded.value().faults.empty() && a.rig.kind == "serial")
    std::cerr << "rig run: warning: " << a.file
              << ": the scenario's faults: apply on --rig sim and firmware-sim only; the "
              << "serial rig runs without them\n";
  runner::RunOptions opt;
  opt.results_dir = a.results;
  // One SIGINT/SIGTERM handler for the process: the rig ends the running step with ESTOP and the
  // record says ABORTED; a second signal writes ESTOP to the table and exits at once.
  run::StopRequest& stop = run::StopRequest::process();
  stop.install_signal_handlers();
  const runner::RunResult r = runner::run_scenario(loaded.value(), *rig, a.repetition, opt);
  stop.restore_signal_handlers();
  store_in_db(a, r);
  if (a.json) {
    std::cout << record::to_json(r.record).dump(2) << "\n";
  } else {
    fmt::print("{}: {}{}\n", loaded.value().name, r.outcome,
               r.record.reason.empty() ? "" : " (" + r.record.reason + ")");
    for (const auto& [alg, v] :
         r.record.algorithms.value_or(std::map<std::string, record::AlgorithmRecord>{})) {
      std::string line = fmt::format("  {:<10} {:<5}", alg, v.outcome);
      for (const char* k : {"final_position_error", "final_yaw_error", "dominant_frequency_error_1",
                            "peak_to_peak_error_1"}) {
        if (const record::MetricRecord* m = v.find(k); m && m->value)
          line += fmt::format("  {} {:.4g} {}", k, *m->value, m->unit);
      }
      fmt::print("{}\n", line);
    }
    fmt::print("record: {}\n", (r.dir / "record.json").string());
  }
  if (r.outcome == "PASS") return 0;
  if (r.outcome == "FAIL") return 1;
  if (r.outcome == "ABORTED") return 128 + (stop.signal() != 0 ? stop.signal() : SIGINT);
  return 3;
}
}  // namespace

void add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  auto* cmd = app.add_subcommand("run", "run one scenario on a rig and score it");
  cmd->add_option("file", args->file, "scenario YAML")->required();
  add_rig_options(*cmd, args->rig, /*unattended=*/false);
  cmd->add_option("--results", args->results, "folder of run folders")->capture_default_str();
  cmd->add_option("--repetition", args->repetition, "repetition index: seed = scenario seed + K");
  cmd->add_flag("--json", args->json, "print the run record on standard output");
  cmd->add_option("--db", args->db, "results database (default: RESULTS/results.sqlite)");
  cmd->add_flag("--no-db", args->no_db, "do not write the results database");
  cmd->callback([args] {
    const int rc = run(*args);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace rig::commands
