#pragma once
// Run folders for the report and compare tests, made by the real `rig run` on the thesis
// scenarios (two repetitions of experiment 1, one shaking-table run), once per test process.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/rig_command.h"

namespace rig_test {

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

/// A fresh folder under the system temp folder, removed when the process ends.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Runs `rig run SCENARIO --results DIR --repetition K` and returns the run folder.
inline std::filesystem::path rig_run(const std::string& scenario, const std::filesystem::path& dir,
                                     int repetition) {
  const auto r = run_rig("run " + std::string(RIG_SOURCE_DIR) + "/scenarios/thesis/" + scenario +
                             ".yaml --results " + dir.string() + " --repetition " +
                             std::to_string(repetition) + " --json",
                         false);
  EXPECT_LE(r.exit_code, 1) << r.output;
  const auto record = nlohmann::json::parse(r.output, nullptr, false);
  if (record.is_discarded() || !record.contains("run_id")) {
    ADD_FAILURE() << "rig run printed no record: " << r.output;
    return {};
  }
  return dir / record["run_id"].get<std::string>();
}

/// Loose run folders: exp1_x_plus repetitions 0 and 1, shaker_6_25hz repetition 0.
struct RunFolders {
  TempDir root{"rig-report-runs"};
  std::filesystem::path results = root.path() / "results";
  std::vector<std::filesystem::path> runs;
};

inline const RunFolders& shared_runs() {
  static const std::unique_ptr<RunFolders> f = [] {
    auto folders = std::make_unique<RunFolders>();
    folders->runs.push_back(rig_run("exp1_x_plus", folders->results, 0));
    folders->runs.push_back(rig_run("exp1_x_plus", folders->results, 1));
    folders->runs.push_back(rig_run("shaker_6_25hz", folders->results, 0));
    return folders;
  }();
  return *f;
}

/// Follows a record field path such as "algorithms.hikz.metrics.final_position_error.value" or
/// "references[1].value"; null when a part is missing.
inline nlohmann::json json_at(const nlohmann::json& j, const std::string& path) {
  const nlohmann::json* cur = &j;
  std::size_t i = 0;
  while (i < path.size()) {
    std::size_t end = path.find_first_of(".[", i);
    const std::string key = path.substr(i, end == std::string::npos ? std::string::npos : end - i);
    if (!key.empty()) {
      if (!cur->is_object() || !cur->contains(key)) return nullptr;
      cur = &(*cur)[key];
    }
    if (end == std::string::npos) break;
    if (path[end] == '[') {
      const std::size_t close = path.find(']', end);
      const std::size_t idx = std::stoul(path.substr(end + 1, close - end - 1));
      if (!cur->is_array() || idx >= cur->size()) return nullptr;
      cur = &(*cur)[idx];
      i = close + 1;
      if (i < path.size() && path[i] == '.') ++i;
    } else {
      i = end + 1;
    }
  }
  return *cur;
}

}  // namespace rig_test
