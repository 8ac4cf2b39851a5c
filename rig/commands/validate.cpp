#include "rig/commands/validate.h"

#include <fmt/core.h>

#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rig/scenario/scenario_loader.h"

namespace rig::commands {

namespace {

/// Exit code for "some scenario is invalid" (1 is left for failures of the program itself).
constexpr int kInvalidScenario = 2;

const char* kind_name(scenario::ErrorKind k) {
  switch (k) {
    case scenario::ErrorKind::kInvalidInput:
      return "invalid_input";
    case scenario::ErrorKind::kSystemFailure:
      return "system_failure";
    case scenario::ErrorKind::kNotSupported:
      return "not_supported";
  }
  return "unknown";
}

int run_validate(const std::vector<std::string>& files, bool json) {
  bool all_ok = true;
  nlohmann::json out = nlohmann::json::array();
  for (const auto& file : files) {
    const scenario::LoadResult r = scenario::load_scenario_file(file);
    nlohmann::json entry = {{"file", file}, {"ok", r.ok()}};
    if (r.ok()) {
      const auto& s = r.value();
      const double duration = scenario::nominal_duration_s(s);
      entry["name"] = s.name;
      entry["steps"] = s.steps.size();
      entry["duration_s"] = duration;
      entry["diagnostics"] = nlohmann::json::array();
      if (!json) fmt::print("{}: OK ({} steps, {:.1f} s)\n", file, s.steps.size(), duration);
    } else {
      all_ok = false;
      nlohmann::json diags = nlohmann::json::array();
      for (const auto& d : r.errors()) {
        diags.push_back({{"file", d.file},
                         {"line", d.line},
                         {"column", d.column},
                         {"severity", "error"},
                         {"kind", kind_name(d.kind)},
                         {"message", d.message}});
        if (!json) fmt::print("{}\n", d.to_string());
      }
      entry["diagnostics"] = diags;
    }
    out.push_back(entry);
  }
  if (json) fmt::print("{}\n", out.dump(2));
  return all_ok ? 0 : kInvalidScenario;
}

}  // namespace

void add_validate_command(CLI::App& app) {
  struct Options {
    std::vector<std::string> files;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("validate", "check scenario files without moving anything");
  cmd->add_option("files", opt->files, "scenario YAML files")->required();
  cmd->add_flag("--json", opt->json, "print the results and diagnostics as JSON");
  cmd->callback([opt] {
    const int code = run_validate(opt->files, opt->json);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace rig::commands
