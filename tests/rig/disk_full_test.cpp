// A disk that fills (tests/support/rig_command.h: a file-size limit makes writes fail as a full
// disk does) or has too little room: the run's record says what was lost and nothing else is,
// no half-written file is left, and a run that cannot fit is refused before anything moves.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <vector>

#include "support/reliability_log.h"
#include "support/rig_command.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kScenario = std::string(RIG_SOURCE_DIR) + "/scenarios/faults/short_move.yaml";

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / (name + "-" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

/// The one run folder under `results` (empty when there is none), and every leftover entry.
fs::path only_run(const fs::path& results, std::vector<std::string>* others = nullptr) {
  fs::path run;
  for (const auto& e : fs::directory_iterator(results)) {
    const std::string name = e.path().filename().string();
    if (e.is_directory() && name.front() != '.')
      run = e.path();
    else if (others)
      others->push_back(name);
  }
  return run;
}

json read_json(const fs::path& f) {
  std::ifstream in(f);
  return json::parse(in);
}

TEST(DiskFull, FilesThatDoNotFitCostTheRunItsFilesNotItsScores) {
  TempDir dir("rig-disk-full");
  // GIVEN no file may grow past 100 KiB: the 4 s run's estimate track (~440 KB) and IMU series
  // (~260 KB) cannot be written, its magnetometer series (~24 KB) and record can
  const auto r = rig_test::run_rig_with_file_limit(
      "run " + kScenario + " --results " + dir.path.string() + " --no-db", 100);
  const fs::path run = only_run(dir.path);
  ASSERT_FALSE(run.empty()) << r.output;
  // THEN the record is whole, says ERROR and why, and keeps the scores (the estimators saw the
  // whole recording)
  const json rec = read_json(run / "record.json");
  EXPECT_EQ(rec["outcome"], "ERROR");
  const std::string reason = rec["reason"];
  EXPECT_NE(reason.find("could not all be written"), std::string::npos) << reason;
  EXPECT_NE(reason.find("File too large"), std::string::npos) << reason;
  EXPECT_TRUE(rec["algorithms"]["ikz_cf"]["metrics"].contains("final_position_error"))
      << rec["algorithms"].dump();
  // AND `files` lists exactly the files that are there, and no temporary file is left
  std::set<std::string> listed, present;
  for (const auto& [k, v] : rec["files"].items())
    if (v.is_string()) listed.insert(v.get<std::string>());
  for (const auto& e : fs::directory_iterator(run))
    if (e.path().filename() != "record.json") present.insert(e.path().filename().string());
  EXPECT_EQ(listed, present);
  EXPECT_EQ(present.count("mag.csv"), 1u);
  EXPECT_EQ(present.count("imu.csv"), 0u);
  EXPECT_EQ(r.exit_code, 3) << r.output;  // the command says the run is not a PASS
  rig_test::record_outcome(
      "fault", "disk full while writing a run's series (files limited to 100 KiB)", 1,
      "run ERROR with its scores; files lists the " + std::to_string(present.size()) +
          " file(s) written; no temporary file left",
      !HasFailure());
}

TEST(DiskFull, ARecordThatCannotBeWrittenIsAnErrorNamingWhereTheDataIs) {
  TempDir dir("rig-disk-full-record");
  // GIVEN nothing at all can be written
  const auto r = rig_test::run_rig_with_file_limit(
      "run " + kScenario + " --results " + dir.path.string() + " --no-db", 0);
  // THEN the command fails and says the record could not be written, and where the rest is
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("the run record could not be written"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(".partial"), std::string::npos) << r.output;
  // AND no folder looks like a whole run
  std::vector<std::string> others;
  EXPECT_TRUE(only_run(dir.path, &others).empty());
  rig_test::record_outcome("fault", "disk full: not even the run record fits", 1,
                           "exit 1, the message names the staging folder; no run folder made",
                           !HasFailure());
}

TEST(DiskFull, ARunThatCannotFitIsRefusedBeforeAnythingMoves) {
  TempDir dir("rig-disk-small");
  // GIVEN a 512 KiB filesystem (tmpfs: needs the mount privilege, which root has)
  if (::mount("tmpfs", dir.path.c_str(), "tmpfs", 0, "size=512k") != 0)
    GTEST_SKIP() << "cannot mount a small tmpfs here (" << std::strerror(errno) << "): not root?";
  struct Unmount {
    fs::path p;
    ~Unmount() { ::umount(p.c_str()); }
  } unmount{dir.path};
  // WHEN a run that needs about 1.6 MB is started there
  const auto r =
      rig_test::run_rig("run " + kScenario + " --results " + dir.path.string() + " --no-db --json");
  // THEN it is refused with the room it has and needs, before the rig ran a step
  const fs::path run = only_run(dir.path);
  ASSERT_FALSE(run.empty()) << r.output;
  const json rec = read_json(run / "record.json");
  EXPECT_EQ(rec["outcome"], "ERROR");
  const std::string reason = rec["reason"];
  EXPECT_NE(reason.find("not enough room"), std::string::npos) << reason;
  EXPECT_NE(reason.find("nothing was moved"), std::string::npos) << reason;
  EXPECT_FALSE(rec.contains("steps")) << "the rig ran";
  EXPECT_FALSE(rec["timing"].contains("execute_s")) << "the rig ran";
  // AND with room enough the same run goes
  const auto free_run = rig_test::run_rig(
      "run " + kScenario + " --results " +
      (dir.path.parent_path() / ("rig-disk-roomy-" + std::to_string(::getpid()))).string() +
      " --no-db");
  EXPECT_EQ(free_run.output.find("not enough room"), std::string::npos) << free_run.output;
  fs::remove_all(dir.path.parent_path() / ("rig-disk-roomy-" + std::to_string(::getpid())));
  rig_test::record_outcome(
      "bad input", "a run that does not fit the results disk (512 KiB free, ~1.6 MB needed)", 1,
      "refused before the rig ran: " + reason, !HasFailure());
}

}  // namespace
