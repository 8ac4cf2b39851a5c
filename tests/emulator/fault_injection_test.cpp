// Faults injected into the firmware-sim rig (rig-firmware-sim --fault, docs/emulator.md) and
// what the host and the firmware must do about each (docs/reliability.md, "Faults"). Every run
// is `rig run --rig firmware-sim` on scenarios/faults/short_move.yaml (a 0.2 m move of 2.5 s
// between short rests), under `timeout -s KILL` and a watchdog, so no fault can hang the suite.
// The oracle is the emulator's own account in the run folder: emulator_faults.jsonl (when each
// fault began, on the table controller's clock) and emulator_truth.csv (the step count of each
// axis every millisecond of that clock), not what the host believes.
#include <fcntl.h>
#include <fmt/core.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "protocols/messages.h"
#include "rig/io/csv_table.h"
#include "rig/serial/firmware_sim_rig.h"
#include "rig/serial/raw_capture.h"
#include "rig/sim/crystal_clock.h"
#include "support/emulator_process.h"
#include "support/reliability_log.h"
#include "support/watchdog.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
/// A message with the source tree's path taken off the files it names (for the docs' tables).
std::string relative_to_source(std::string text) {
  const std::string root = std::string(RIG_SOURCE_DIR) + "/";
  for (auto at = text.find(root); at != std::string::npos; at = text.find(root))
    text.erase(at, root.size());
  return text;
}

constexpr double kRunLimitS = 90.0;  // one rig run: ~6 s paced, far more on a loaded machine
const std::string kScenario = std::string(RIG_SOURCE_DIR) + "/scenarios/faults/short_move.yaml";
constexpr double kMoveSteps = 16000.0;  // 0.2 m at 80 000 microsteps per metre
/// The firmware's dead-man (1 s without a byte from the host) plus its braking from 0.1 m/s
/// at 1 m/s^2 (0.1 s), the step segments already queued (32 x 256 us), its 0.5 ms housekeeping
/// period and the truth file's 1 ms rows.
constexpr double kDeadManBoundMs = 1000.0 + 100.0 + 8.2 + 0.5 + 1.0;

struct TruthRow {
  double t_us = 0.0;
  long long steps0 = 0;
};

struct FaultRun {
  int exit_code = -1;
  std::string output;
  json record;
  fs::path dir;
  std::vector<json> log;
  std::vector<TruthRow> truth;

  std::string reason() const { return record.value("reason", std::string()); }
  std::string info(const std::string& key) const {
    const auto& i = record["rig"]["info"];
    return i.contains(key) ? i[key].get<std::string>() : std::string();
  }
  /// The first log line of `event` for a fault whose text starts with `kind`.
  const json* event(const std::string& kind, const std::string& ev) const {
    for (const auto& j : log)
      if (j.value("event", "") == ev && j.value("fault", "").rfind(kind, 0) == 0) return &j;
    return nullptr;
  }
  const json* summary(const std::string& ev, const std::string& device,
                      const std::string& direction = "") const {
    for (const auto& j : log)
      if (j.value("event", "") == ev && j.value("device", "") == device &&
          (direction.empty() || j.value("direction", "") == direction))
        return &j;
    return nullptr;
  }
  /// Table-clock time of the last change of axis 0's step count, us (-1: it never moved).
  double last_motion_us() const {
    double t = -1.0;
    for (std::size_t i = 1; i < truth.size(); ++i)
      if (truth[i].steps0 != truth[i - 1].steps0) t = truth[i].t_us;
    return t;
  }
  double first_motion_us() const {
    for (std::size_t i = 1; i < truth.size(); ++i)
      if (truth[i].steps0 != truth[i - 1].steps0) return truth[i].t_us;
    return -1.0;
  }
  long long final_steps() const { return truth.empty() ? 0 : truth.back().steps0; }
};

std::string shell_quote(const std::string& s) { return "'" + s + "'"; }

std::vector<TruthRow> read_truth(const fs::path& file) {
  std::vector<TruthRow> rows;
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);  // header: t_us, ..., axis0_steps (column 18), ...
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    TruthRow r;
    for (int c = 0; std::getline(ss, cell, ','); ++c) {
      if (c == 0) r.t_us = std::stod(cell);
      if (c == 17) r.steps0 = std::stoll(cell);
    }
    rows.push_back(r);
  }
  return rows;
}

std::vector<json> read_log(const fs::path& file) {
  std::vector<json> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) out.push_back(json::parse(line));
  return out;
}

/// `rig run SCENARIO --results RESULTS --no-db --json EXTRA`, under a hard kill after
/// kRunLimitS; the emulator's files are read from the run folder when it kept them.
FaultRun run_rig(const fs::path& results, const std::string& scenario, const std::string& extra) {
  const std::string cmd =
      fmt::format("timeout -s KILL {:.0f} {} run {} --results {} --no-db --json {} 2>/dev/null",
                  kRunLimitS, RIG_BINARY, scenario, results.string(), extra);
  FaultRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  const auto brace = r.output.find('{');
  if (brace == std::string::npos) return r;
  r.record = json::parse(r.output.substr(brace));
  r.dir = results / r.record.value("run_id", std::string());
  if (fs::exists(r.dir / "emulator_faults.jsonl"))
    r.log = read_log(r.dir / "emulator_faults.jsonl");
  if (fs::exists(r.dir / "emulator_truth.csv")) r.truth = read_truth(r.dir / "emulator_truth.csv");
  return r;
}

/// `rig run --rig firmware-sim` with faults.
FaultRun run_with_faults(const fs::path& results, const std::vector<std::string>& faults,
                         const std::string& extra = "", const std::string& scenario = kScenario) {
  std::string more = "--rig firmware-sim " + extra;
  for (const auto& f : faults) more += " --fault " + shell_quote(f);
  return run_rig(results, scenario, more);
}

/// Whether the emulator kept pace with the wall clock during a run, from the table clock's fit
/// in the record ("offset_s ... drift_ppm D residual_us R ..."). The recording's time base is
/// the devices' clocks (docs/serial.md, "Time base"), but the faults these tests inject act in
/// host time (a dropped byte, a stalled link), and what they do to the scores depends on how
/// far the emulator fell behind meanwhile; those checks hold while it runs near real time:
/// within 5 % and with the fit's residual under 5 ms. A test states that requirement with this
/// and skips only those checks otherwise, saying the pace it measured; everything judged in
/// emulated or device time is checked regardless.
struct EmulatorPace {
  double drift = 0.0, residual_s = 0.0;
  bool kept() const { return std::abs(drift) < 0.05 && residual_s < 0.005; }
  std::string text() const {
    return fmt::format(
        "the emulator ran {:.1f} % off real time (table clock fit residual {:.1f} ms)",
        drift * 100.0, residual_s * 1e3);
  }
};
EmulatorPace emulator_pace(const std::string& table_clock) {
  EmulatorPace p;
  const auto d = table_clock.find("drift_ppm "), r = table_clock.find("residual_us ");
  if (d != std::string::npos) p.drift = std::stod(table_clock.substr(d + 10)) * 1e-6;
  if (r != std::string::npos) p.residual_s = std::stod(table_clock.substr(r + 12)) * 1e-6;
  return p;
}

/// One "key N" field of a link statistics line ("frames 12 bytes_in 340 ...").
long long link_field(const std::string& stats, const std::string& key) {
  const auto k = stats.find(key + " ");
  return k == std::string::npos ? -1 : std::stoll(stats.substr(k + key.size() + 1));
}

class FirmwareSimFaults : public ::testing::Test {
 protected:
  void SetUp() override {
#ifndef RIG_HAVE_FIRMWARE_ELFS
    GTEST_SKIP() << "the firmware ELFs are not built here (avr-gcc or arduino-core-avr missing)";
#endif
    std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    for (char& c : name)
      if (c == '/') c = '_';  // a parameterised test's name ("Test/0") is one folder
    dir_ = fs::temp_directory_path() / fmt::format("rig-faults-{}-{}", ::getpid(), name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);  // kept for a look when something failed
  }
  fs::path dir_;
};

// ------------------------------------------------------------------ corruption, drops, repeats

TEST_F(FirmwareSimFaults, CorruptedDroppedAndRepeatedBytesAreAllDetectedAndTheRunCompletes) {
  rig_test::Watchdog wd(2 * kRunLimitS);
  // GIVEN byte faults both ways on both links: 1e-3 of the bytes to the host corrupted, 5e-4
  // dropped and 5e-4 repeated; to the table 5e-3 of the command bytes corrupted
  const auto r = run_with_faults(dir_, {"corrupt,device=both,dir=to-host,rate=1e-3,seed=3",
                                        "drop,device=both,dir=to-host,rate=5e-4,seed=4",
                                        "duplicate,device=both,dir=to-host,rate=5e-4,seed=5",
                                        "corrupt,device=table,dir=to-device,rate=5e-3,seed=6"});
  ASSERT_FALSE(r.record.is_null()) << r.output.substr(0, 2000);
  // THEN the run completes: every command got through within its retries
  EXPECT_NE(r.record["outcome"], "ERROR") << r.reason();
  const json* imu_bytes = r.summary("bytes", "imu", "to-host");
  const json* imu_frames = r.summary("frames", "imu");
  ASSERT_TRUE(imu_bytes && imu_frames) << "no counters in the emulator's fault log";
  const long long hit = (*imu_bytes)["corrupted"].get<long long>() +
                        (*imu_bytes)["dropped"].get<long long>() +
                        (*imu_bytes)["duplicated"].get<long long>();
  ASSERT_GT(hit, 10) << "the faults did not fire: the test proves nothing";
  // AND every frame the IMU sent is accounted for: delivered + counted missing = sent (the
  // emulator counts them before the faults), give or take the last frames after the host's
  // final read
  const std::string imu = r.info("imu.link");
  const long long delivered = link_field(imu, "frames"), lost = link_field(imu, "lost");
  const long long sent = (*imu_frames)["frames"].get<long long>();
  EXPECT_GT(lost, 0) << imu;
  EXPECT_LE(delivered + lost, sent) << imu;
  EXPECT_GE(delivered + lost, sent - 3) << imu << " sent " << sent;
  EXPECT_GT(link_field(imu, "crc_errors") + link_field(imu, "bad_length"), 0) << imu;
  // AND no damaged frame reached the recording: decode the host's raw capture; every IMU
  // sample keeps the streamer's 2 ms cadence against its own index and reads about 1 g
  const auto cap = rig::serial::read_raw_capture(r.dir / "raw_imu.rcap");
  protocols::FrameStats st;
  const auto frames = rig::serial::captured_frames(cap, &st);
  EXPECT_EQ(static_cast<long long>(st.frames), delivered);
  std::optional<double> offset_us;
  long long bad = 0, samples = 0;
  for (const auto& cf : frames) {
    const auto s = protocols::decode_imu_sample(cf.frame);
    if (!s) continue;
    ++samples;
    const double off =
        static_cast<double>(s->t_us) - 2000.0 * (1.0 + 50e-6) * s->sample_index;  // +50 ppm crystal
    if (!offset_us) offset_us = off;
    auto be16 = [&](std::size_t k) {
      return static_cast<double>(static_cast<std::int16_t>((s->regs[k] << 8) | s->regs[k + 1]));
    };
    const double g = std::sqrt(be16(0) * be16(0) + be16(2) * be16(2) + be16(4) * be16(4)) /
                     8192.0;  // +-4 g: 8192 LSB/g
    if (std::abs(off - *offset_us) > 200.0 || g < 0.9 || g > 1.1) ++bad;
  }
  EXPECT_GT(samples, 1000);
  EXPECT_EQ(bad, 0);
  // AND the retransmissions are bounded: at most 5 per line, and they happened
  const std::string table = r.info("table.link");
  const long long lines = link_field(table, "lines"), rtx = link_field(table, "retransmissions");
  EXPECT_GT(rtx, 0) << table;
  EXPECT_LE(rtx, 5 * lines) << table;
  rig_test::record_outcome(
      "fault", "corrupted/dropped/repeated bytes (1e-3/5e-4/5e-4 to host, 5e-3 to table)", 1,
      fmt::format("run {}; IMU {} bytes hit, {} frames sent = {} delivered + {} counted missing "
                  "(+{} after the last read); "
                  "{} damaged samples delivered; table {} retransmissions for {} lines",
                  r.record.value("outcome", "?"), hit, sent, delivered, lost,
                  sent - delivered - lost, bad, rtx, lines),
      !HasFailure());
}

// ------------------------------------------------------------------ dead-man, silence

/// Forks `rig run` in its own process group so it can be stopped and killed like a crashed host.
pid_t spawn_rig(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    const int devnull = open("/dev/null", O_RDWR);
    dup2(devnull, STDOUT_FILENO);
    dup2(devnull, STDERR_FILENO);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(RIG_BINARY));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(RIG_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}

/// The one staging folder (.*.partial) of a running rig run.
fs::path staging_dir(const fs::path& results) {
  if (!fs::exists(results)) return {};
  for (const auto& e : fs::directory_iterator(results))
    if (e.path().filename().string().rfind('.', 0) == 0 && e.path().extension() == ".partial")
      return e.path();
  return {};
}

/// Waits (bounded) until pred() holds; false on timeout.
template <typename P>
bool wait_for(P pred, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return pred();
}

/// Waits (bounded) until the rig process `pid` writing runs into `results` has begun its move:
/// the running run's staging folder holds a table capture with MOTION_START. Returns that
/// folder, or kills the process group and returns an empty path when it never does.
fs::path wait_until_moving(pid_t pid, const fs::path& results) {
  fs::path staging;
  const bool moving = wait_for(
      [&] {
        staging = staging_dir(results);
        if (staging.empty() || !fs::exists(staging / "raw_table.rcap")) return false;
        for (const auto& f : rig::serial::captured_frames(
                 rig::serial::read_raw_capture(staging / "raw_table.rcap")))
          if (const auto e = protocols::decode_event(f.frame);
              e && e->event == RIG_EVENT_MOTION_START)
            return true;
        return false;
      },
      40.0);
  if (moving) return staging;
  kill(-pid, SIGKILL), waitpid(pid, nullptr, 0);
  return {};
}

TEST_F(FirmwareSimFaults, FirmwareDeadManStopsTheTableWhenTheHostVanishesMidMove) {
  rig_test::Watchdog wd(kRunLimitS);
  // GIVEN a run whose host process freezes (SIGSTOP) mid-move: no heartbeat, no line
  const pid_t pid =
      spawn_rig({"run", kScenario, "--rig", "firmware-sim", "--results", dir_.string(), "--no-db"});
  ASSERT_GT(pid, 0);
  const fs::path staging = wait_until_moving(pid, dir_);
  ASSERT_FALSE(staging.empty()) << "the move never started";
  // 0.3 s into the move: the dead-man (1 s) trips in its cruise, before its own deceleration at 2 s
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGSTOP);  // the host is gone, its ports still open: only the firmware can stop
  // WHEN the firmware is left alone for 1.6 s of its own time (its dead-man timeout is 1 s;
  // on a loaded machine the emulator runs slower than the wall clock)
  const double stopped_at = rig::serial::last_truth_time_s(staging / "emulator_truth.csv");
  const bool waited = wait_for(
      [&] {
        return rig::serial::last_truth_time_s(staging / "emulator_truth.csv") >= stopped_at + 1.6;
      },
      40.0);
  kill(pid, SIGKILL);  // the emulator (its own process group, not stopped) sees its stdin close and
                       // writes its logs
  waitpid(pid, nullptr, 0);
  const fs::path log_file = staging / "emulator_faults.jsonl";
  ASSERT_TRUE(
      wait_for([&] { return fs::exists(log_file) && read_log(log_file).size() >= 9; }, 10.0));
  std::this_thread::sleep_for(
      std::chrono::milliseconds(300));  // the truth file is closed after the log
  FaultRun r;
  r.log = read_log(log_file);
  r.truth = read_truth(staging / "emulator_truth.csv");
  const json* host = r.summary("host_bytes", "table");
  ASSERT_TRUE(host);
  const double last_host_us = (*host)["last_table_us"].get<double>();
  EXPECT_TRUE(waited) << "the emulator did not get 1.6 s further within 40 s";
  // THEN the table stopped on its own, short of the commanded move, within the dead-man
  // timeout (1 s after the last byte from the host) plus the deceleration from 0.1 m/s at the
  // axis's 1 m/s^2 (0.1 s), the segments already queued (32 x 256 us = 8.2 ms), its 0.5 ms
  // housekeeping period and the truth's 1 ms rows: 1110 ms
  const double stop_ms = (r.last_motion_us() - last_host_us) / 1e3;
  EXPECT_LT(r.final_steps(), kMoveSteps);
  EXPECT_GT(r.final_steps(), 0);
  EXPECT_GE(stop_ms, 1000.0);
  EXPECT_LE(stop_ms, kDeadManBoundMs);
  rig_test::record_outcome(
      "fault", "host vanished mid-move (rig run SIGSTOPped, then kill -9)", 1,
      fmt::format("firmware dead-man stopped the table {:.0f} ms after the host's last byte "
                  "(bound 1110 ms); {} of {} steps done",
                  stop_ms, r.final_steps(), kMoveSteps),
      !HasFailure());
}

TEST_F(FirmwareSimFaults, SilentLineToTheTableEndsTheRunAndTheFirmwareStopsOnItsOwn) {
  rig_test::Watchdog wd(kRunLimitS);
  // GIVEN the line to the table goes silent 0.5 s into the move (nothing the host sends arrives)
  const auto r = run_with_faults(dir_, {"silence,device=table,dir=to-device,at=step+0.5"});
  ASSERT_FALSE(r.record.is_null()) << r.output.substr(0, 2000);
  const json* begin = r.event("silence", "begin");
  ASSERT_TRUE(begin);
  const double fault_us = (*begin)["table_us"].get<double>();
  // THEN the host gives up within its bounds (no ACK to a CLOCK query after 5 retries, or
  // the firmware's dead-man alarm) and says why and how far it got
  EXPECT_EQ(r.record["outcome"], "ERROR");
  EXPECT_NE(r.reason().find("table link"), std::string::npos) << r.reason();
  EXPECT_EQ(r.record["progress"]["steps_done"], 1) << r.record["progress"].dump();
  EXPECT_NE(r.record["progress"]["failed_step"].get<std::string>().find("X+ move"),
            std::string::npos);
  // AND the table stopped within the dead-man bound of the silence (its last byte came at
  // most one 200 ms heartbeat before it), before the end of the move
  const double stop_ms = (r.last_motion_us() - fault_us) / 1e3;
  EXPECT_LT(r.final_steps(), kMoveSteps);
  EXPECT_GE(stop_ms, 800.0);
  EXPECT_LE(stop_ms, kDeadManBoundMs);
  const double total_s = r.record["timing"]["total_s"].get<double>();
  rig_test::record_outcome(
      "fault", "line to the table silent mid-move", 1,
      fmt::format(
          "run ERROR after {:.1f} s ('{}'); table stopped {:.0f} ms after the silence by its "
          "dead-man (bound 1110 ms); {} of {} steps",
          total_s, r.reason().substr(0, 90), stop_ms, r.final_steps(), kMoveSteps),
      !HasFailure());
}

// ------------------------------------------------------------------ unplug, IMU stop: host stops
// the table

TEST_F(FirmwareSimFaults, UnpluggedImuMidMoveStopsTheTableAtOnce) {
  rig_test::Watchdog wd(kRunLimitS);
  // GIVEN the IMU streamer's port closes 0.5 s into the move and comes back 1 s later
  const auto r = run_with_faults(dir_, {"unplug,device=imu,at=step+0.5,for=1"});
  ASSERT_FALSE(r.record.is_null()) << r.output.substr(0, 2000);
  const json* begin = r.event("unplug", "begin");
  const json* end = r.event("unplug", "end");
  ASSERT_TRUE(begin);
  // THEN the host sees the port go, sends ESTOP, and the table stops within 50 ms
  const double stop_ms = (r.last_motion_us() - (*begin)["table_us"].get<double>()) / 1e3;
  EXPECT_LT(stop_ms, 50.0);
  EXPECT_LT(r.final_steps(), kMoveSteps);
  EXPECT_EQ(r.record["outcome"], "ERROR");
  EXPECT_NE(r.reason().find("imu link"), std::string::npos) << r.reason();
  EXPECT_NE(r.reason().find("unplugged"), std::string::npos) << r.reason();
  EXPECT_TRUE(r.record["progress"]["safe_stop_sent"].get<bool>());
  EXPECT_EQ(r.record["progress"]["steps_done"], 1);
  // AND the port came back under a new name, which the emulator announced
  if (end) {
    EXPECT_TRUE((*end).contains("port"));
  }
  rig_test::record_outcome(
      "fault", "IMU unplugged mid-move (pty closed, back after 1 s)", 1,
      fmt::format("host ESTOP; table stopped {:.1f} ms after the unplug (bound 50 ms); run ERROR, "
                  "progress: 1 of 3 steps, failed in the move",
                  stop_ms),
      !HasFailure());
}

TEST_F(FirmwareSimFaults, UnpluggedTableMidMoveIsStoppedByItsDeadMan) {
  rig_test::Watchdog wd(kRunLimitS);
  // GIVEN the table's own port closes 0.5 s into the move (the board keeps its power)
  const auto r = run_with_faults(dir_, {"unplug,device=table,at=step+0.5,for=2"});
  ASSERT_FALSE(r.record.is_null()) << r.output.substr(0, 2000);
  const json* begin = r.event("unplug", "begin");
  ASSERT_TRUE(begin);
  // THEN the host cannot reach it (its ESTOP fails and the record says so) and the firmware's
  // dead-man stops it within 1 s + 0.1 s deceleration of its last byte
  const double stop_ms = (r.last_motion_us() - (*begin)["table_us"].get<double>()) / 1e3;
  EXPECT_EQ(r.record["outcome"], "ERROR");
  EXPECT_NE(r.reason().find("table link"), std::string::npos) << r.reason();
  EXPECT_FALSE(r.record["progress"]["safe_stop_sent"].get<bool>());
  EXPECT_LT(r.final_steps(), kMoveSteps);
  EXPECT_GE(stop_ms, 800.0);
  EXPECT_LE(stop_ms, kDeadManBoundMs);
  rig_test::record_outcome(
      "fault", "table unplugged mid-move", 1,
      fmt::format(
          "host: ERROR at once, ESTOP could not be sent (recorded); firmware dead-man stopped "
          "the table {:.0f} ms after the unplug (bound 1110 ms)",
          stop_ms),
      !HasFailure());
}

class ImuStop : public FirmwareSimFaults, public ::testing::WithParamInterface<const char*> {};

TEST_P(ImuStop, TheHostStopsTheTableWithinItsStreamTimeout) {
  rig_test::Watchdog wd(kRunLimitS);
  // GIVEN the MPU-9250 dies 0.5 s into the move: no I2C answer (the streamer raises
  // ALARM_SENSOR_LOST) or no data-ready (the stream just stops)
  const std::string mode = GetParam();
  const auto r = run_with_faults(dir_, {"imu-stop,mode=" + mode + ",at=step+0.5"});
  ASSERT_FALSE(r.record.is_null()) << r.output.substr(0, 2000);
  const json* begin = r.event("imu-stop", "begin");
  ASSERT_TRUE(begin);
  const json* host = r.summary("host_bytes", "table");
  ASSERT_TRUE(host) << "no host_bytes line in the emulator's log";
  // THEN the host stops the table: at once on the alarm, or within its 500 ms stream timeout
  // plus one 20 ms watchdog period, and the ESTOP's way (50 ms). Each part is judged in the time
  // line it lives in, so that neither the host's load nor the emulator's pace enters another's:
  // - the host's: the timeout runs on the host's clock, and its watchdog runs when the host gets
  //   a core; on a loaded machine it fires late, and the host says how late (the silence it saw,
  //   in the reason): never early, at most 200 ms late (the host's real-time requirement);
  // - the host's and the links' together, in wall-clock time (the emulator logs both time
  //   lines): from the chip's death to the ESTOP byte reaching the table's port, at most the
  //   silence the host saw + the ESTOP's way;
  // - the firmware's, in its own emulated time: from the ESTOP byte to the last step, 2 ms.
  // End to end in emulated time it is then the sum, plus the emulator's own lag behind the wall
  // clock, which is no property of the host or the firmware: reported, bounded only when the
  // emulator kept pace (its fitted drift within 5 %, as the FirmwareSimRig comparisons).
  EXPECT_EQ(r.record["outcome"], "ERROR");
  EXPECT_NE(r.reason().find(mode == "nack" ? "ALARM_SENSOR_LOST" : "no IMU sample"),
            std::string::npos)
      << r.reason();
  double silence_ms = 0.0;
  if (mode != "nack") {
    const auto at = r.reason().find("no IMU sample for ");
    ASSERT_NE(at, std::string::npos) << r.reason();
    silence_ms = std::stod(r.reason().substr(at + 18));
    EXPECT_GE(silence_ms, 500.0) << "the host stopped before its stream timeout";
    EXPECT_LE(silence_ms, 500.0 + 20.0 + 200.0)
        << "the host's watchdog fired far later than its period";
  }
  const double host_and_links_ms =
      ((*host)["last_wall_s"].get<double>() - (*begin)["wall_s"].get<double>()) * 1e3;
  const double firmware_ms = (r.last_motion_us() - (*host)["last_table_us"].get<double>()) / 1e3;
  const double stop_ms = (r.last_motion_us() - (*begin)["table_us"].get<double>()) / 1e3;
  EXPECT_LT(host_and_links_ms,
            std::max(500.0 + 20.0, silence_ms) * (mode == "nack" ? 0.0 : 1.0) + 50.0);
  EXPECT_LE(firmware_ms, 2.0);
  const std::string clock = r.info("table.clock");
  const double drift = std::stod(clock.substr(clock.find("drift_ppm ") + 10)) * 1e-6;
  const double bound_ms = (mode == "nack" ? 0.0 : std::max(500.0 + 20.0, silence_ms)) + 50.0 + 2.0;
  if (std::abs(drift) < 0.05) {
    EXPECT_LT(stop_ms, bound_ms) << "emulator drift " << drift;
  }
  EXPECT_LT(r.final_steps(), kMoveSteps);
  rig_test::record_outcome(
      "fault", "IMU stopped mid-move (" + mode + ")", 1,
      fmt::format(
          "host ESTOP; table stopped {:.0f} ms after the chip died (bound {:.0f} ms): the host "
          "saw {:.0f} ms of silence, ESTOP at the table's port {:.0f} ms after the death (wall "
          "clock), last step {:.1f} ms after it (emulated); '{}'",
          stop_ms, bound_ms, silence_ms, host_and_links_ms, firmware_ms, r.reason().substr(0, 60)),
      !HasFailure());
}
INSTANTIATE_TEST_SUITE_P(Modes, ImuStop, ::testing::Values("nack", "no-drdy"));

// ------------------------------------------------------------------ the operator's stop

TEST_F(FirmwareSimFaults, CtrlCDuringACampaignStopsTheTableAndNoFurtherRunStarts) {
  rig_test::Watchdog wd(2 * kRunLimitS);
  // GIVEN a campaign of three repetitions of a move on firmware-sim
  const fs::path out = dir_ / "campaign";
  const pid_t pid = spawn_rig({"campaign", kScenario, "-n", "3", "--rig", "firmware-sim",
                               "--output", out.string(), "--no-db"});
  ASSERT_GT(pid, 0);
  // WHEN the operator presses Ctrl-C 0.3 s into the first run's move (the move lasts 2.5 s)
  ASSERT_FALSE(wait_until_moving(pid, out).empty()) << "the move never started";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);  // to the host only (a terminal's Ctrl-C reaches its group; the emulator has
                      // its own)
  int status = 0;
  const bool exited = wait_for([&] { return waitpid(pid, &status, WNOHANG) == pid; }, 60.0);
  if (!exited) kill(-pid, SIGKILL), waitpid(pid, &status, 0);
  ASSERT_TRUE(exited) << "the campaign did not end after SIGINT";
  // THEN the campaign ends as interrupted (exit 130) with no run of its own: the stopped run is
  // ABORTED, kept in its folder, and not counted (--resume runs it again)
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 130) << "status " << status;
  const json manifest = json::parse(std::ifstream(out / "campaign.json"));
  EXPECT_EQ(manifest["state"], "interrupted");
  EXPECT_EQ(manifest["runs"].size(), 0u) << manifest["runs"].dump();
  std::vector<fs::path> runs;
  for (const auto& e : fs::directory_iterator(out))
    if (e.is_directory() && fs::exists(e.path() / "record.json")) runs.push_back(e.path());
  ASSERT_EQ(runs.size(), 1u) << "a further run started after the stop";
  const json rec = json::parse(std::ifstream(runs[0] / "record.json"));
  EXPECT_EQ(rec["outcome"], "ABORTED");
  EXPECT_NE(rec.value("reason", "").find("stopped by the operator (SIGINT)"), std::string::npos)
      << rec.value("reason", "");
  EXPECT_TRUE(rec["progress"]["stopped_by_operator"].get<bool>());
  EXPECT_TRUE(rec["progress"]["safe_stop_sent"].get<bool>());
  EXPECT_EQ(rec["progress"]["steps_done"], 1) << rec["progress"].dump();
  // AND the emulator's truth shows the axis stopped short of the move, at the ESTOP: no step
  // pulse after the host's last byte (the ESTOP) beyond the firmware's own reaction (its RX
  // interrupt stops the pulses; the truth's rows are 1 ms)
  FaultRun r;
  r.log = read_log(runs[0] / "emulator_faults.jsonl");
  r.truth = read_truth(runs[0] / "emulator_truth.csv");
  const json* host = r.summary("host_bytes", "table");
  ASSERT_TRUE(host) << "no host_bytes line in the emulator's log";
  const double stop_ms = (r.last_motion_us() - (*host)["last_table_us"].get<double>()) / 1e3;
  EXPECT_GT(r.final_steps(), 0);
  EXPECT_LT(r.final_steps(), kMoveSteps);
  EXPECT_LE(stop_ms, 2.0);
  rig_test::record_outcome(
      "stop", "Ctrl-C (SIGINT) mid-move during a firmware-sim campaign of 3 runs", 1,
      fmt::format(
          "campaign exit 130, interrupted, 0 runs counted; run ABORTED ({}), ESTOP sent; the "
          "table's last step {:.1f} ms after the host's last byte, at {} of {} steps; no further "
          "run started",
          relative_to_source(rec["progress"]["failed_step"].get<std::string>()), stop_ms,
          r.final_steps(), kMoveSteps),
      !HasFailure());
}

// ------------------------------------------------------------------ firmware reset

TEST_F(FirmwareSimFaults, TableResetMidMoveIsNoticedAndNothingMovesAfterIt) {
  rig_test::Watchdog wd(kRunLimitS);
  // GIVEN the table controller resets 0.5 s into the move (a watchdog, a brown-out)
  const auto r = run_with_faults(dir_, {"reset,device=table,at=step+0.5"});
  ASSERT_FALSE(r.record.is_null()) << r.output.substr(0, 2000);
  const json* begin = r.event("reset", "begin");
  ASSERT_TRUE(begin);
  const double reset_us = (*begin)["table_us"].get<double>();
  // THEN the host notices the restart (its frame counter started again), asks HELLO, and
  // abandons the run instead of resuming blind; the table must be homed again
  EXPECT_EQ(r.record["outcome"], "ERROR");
  EXPECT_NE(r.reason().find("restarted"), std::string::npos) << r.reason();
  EXPECT_NE(r.reason().find("HELLO after the restart"), std::string::npos) << r.reason();
  EXPECT_NE(r.reason().find("home the table"), std::string::npos) << r.reason();
  // AND no step came after the reset: the host sent nothing the restarted firmware executed
  EXPECT_LE(r.last_motion_us(), reset_us + 1000.0);
  EXPECT_LT(r.final_steps(), kMoveSteps);
  const double noticed_s = r.record["progress"]["elapsed_s"].get<double>();
  rig_test::record_outcome(
      "fault", "table controller reset mid-move", 1,
      fmt::format(
          "host noticed (frame counter restarted; HELLO confirmed), aborted {:.1f} s into the run; "
          "0 steps after the reset; {} of {} steps done",
          noticed_s, r.final_steps(), kMoveSteps),
      !HasFailure());
}

// ------------------------------------------------------------------ re-homing after a reset

TEST_F(FirmwareSimFaults, AfterAResetMidMoveTheNextRunRehomesAndStartsFromTheTrueOrigin) {
  rig_test::Watchdog wd(3 * kRunLimitS);
  // GIVEN one emulator kept running across two runs, as a bench is (the serial rig on its
  // ptys), with a home switch at the table's minimum 5 cm behind the start, and the table
  // controller resetting 3.9 s after its first step pulse: in the first run's move, which runs
  // from about 2.7 s to 5.2 s after it (the run homes the fresh firmware first: 1 s to the
  // switch, 0.7 s back to 0, then 1 s of rest), with more than a second to spare either way
  const std::string scen =
      std::string(RIG_SOURCE_DIR) + "/scenarios/faults/homing_short_travel.yaml";
  const std::string bench =
      std::string(RIG_SOURCE_DIR) + "/tests/emulator/fixtures/homing_bench.yaml";
  const fs::path elfs = fs::path(RIG_BINARY).parent_path() / "firmware";
  const fs::path truth = dir_ / "truth.csv", faults = dir_ / "faults.jsonl";
  rig_test::EmulatorProcess emu(
      (elfs / "table_controller.elf").string(), (elfs / "imu_streamer.elf").string(), scen,
      {"--truth-out", truth.string(), "--fault", "reset,device=table,at=step+3.9", "--fault-log",
       faults.string(), "--no-stdin-watch"});
  const std::string line = emu.first_line(std::chrono::seconds(20));
  ASSERT_FALSE(line.empty()) << "the emulator printed no ports";
  const json ports = json::parse(line);
  const std::string serial = fmt::format(
      "--rig serial --table-port {} --imu-port {} --rig-config {}",
      ports.at("table_port").get<std::string>(), ports.at("imu_port").get<std::string>(), bench);
  // WHEN a run is cut by the reset, and a second run follows on the same table
  const auto first = run_rig(dir_ / "first", scen, serial);
  ASSERT_FALSE(first.record.is_null()) << first.output.substr(0, 2000);
  // (the first run's ESTOP stays latched in the restarted controller: a run that does not say
  // --clear-alarm is refused before anything moves; the operator's flag clears it)
  const auto refused = run_rig(dir_ / "refused", scen, serial);
  ASSERT_FALSE(refused.record.is_null()) << refused.output.substr(0, 2000);
  const auto second = run_rig(dir_ / "second", scen, serial + " --clear-alarm");
  ASSERT_FALSE(second.record.is_null()) << second.output.substr(0, 2000);
  emu.terminate();
  ASSERT_EQ(emu.wait_exit(std::chrono::seconds(5)), 0);
  const auto rows = read_truth(truth);
  const auto log = read_log(faults);
  const json* reset = nullptr;
  for (const auto& j : log)
    if (j.value("event", "") == "begin" && j.value("fault", "").rfind("reset", 0) == 0) reset = &j;
  ASSERT_TRUE(reset) << "the reset did not happen: the test proves nothing";
  // The truth's rows and the fault log share the table's crystal time line.
  const double reset_us = (*reset)["table_us"].get<double>();
  std::size_t at_reset = 0;
  while (at_reset + 1 < rows.size() && rows[at_reset + 1].t_us <= reset_us) ++at_reset;
  ASSERT_LT(at_reset + 1, rows.size()) << "no truth after the reset";
  const long long steps_at_reset = rows[at_reset].steps0;
  // THEN the first run homed the fresh controller, then ended on the reset and said the table
  // must be homed
  EXPECT_NE(first.info("table.homing").find("not homed: HOME"), std::string::npos)
      << first.info("table.homing");
  EXPECT_EQ(first.record["outcome"], "ERROR");
  EXPECT_NE(first.reason().find("restarted"), std::string::npos) << first.reason();
  EXPECT_NE(first.reason().find("home the table"), std::string::npos) << first.reason();
  // AND the reset left the carriage away from the origin (mid-move), a position the restarted
  // firmware does not know (it counts from 0 again)
  EXPECT_GT(steps_at_reset, 800)
      << "the reset came before the move: the table was still at its origin";
  EXPECT_LT(steps_at_reset, 16000);
  // AND a run without --clear-alarm was refused in the configuring phase, naming the alarm
  EXPECT_EQ(refused.record["outcome"], "ERROR");
  EXPECT_NE(refused.reason().find("holds ALARM_ESTOP latched from before this run"),
            std::string::npos)
      << refused.reason();
  EXPECT_NE(refused.reason().find("--clear-alarm"), std::string::npos) << refused.reason();
  EXPECT_EQ(refused.record["progress"]["phase"], "configuring")
      << refused.record["progress"].dump();
  // AND the second run found the controller not homed, homed it (the carriage went to the
  // switch at -0.05 m: -4000 steps), came back to the true origin and ran its move from there
  // (the rig's part always; the scores only while the emulator kept pace: EmulatorPace)
  EXPECT_EQ(second.reason().find("the rig failed"), std::string::npos) << second.reason();
  const EmulatorPace pace = emulator_pace(second.info("table.clock"));
  if (pace.kept()) {
    EXPECT_NE(second.record["outcome"], "ERROR") << second.reason();
  } else {
    std::printf("second run's outcome not judged: %s ('%s')\n", pace.text().c_str(),
                second.reason().c_str());
  }
  EXPECT_NE(second.info("table.homing").find("not homed: HOME"), std::string::npos)
      << second.info("table.homing");
  // (the e-stop the first run sent the restarted firmware was still latched: cleared with
  // UNLOCK at the start of the second and kept in its record)
  EXPECT_EQ(second.info("table.alarm_before_run"), "ALARM_ESTOP");
  long long lowest = 0;
  for (std::size_t i = at_reset; i < rows.size(); ++i) lowest = std::min(lowest, rows[i].steps0);
  EXPECT_LE(lowest, -4000);
  EXPECT_GE(lowest, -4000 - 40);  // the seek stops within a few steps past the switch
  ASSERT_FALSE(rows.empty());
  EXPECT_NEAR(static_cast<double>(rows.back().steps0), 16000.0, 1.0);
  rig_test::record_outcome(
      "fault", "table reset mid-move, then the next run", 1,
      fmt::format(
          "run 1 ERROR (restart noticed, 'home the table'); carriage left at {} steps; run 2 "
          "homed (switch at {} steps), ended at {} steps (16000 from the origin)",
          steps_at_reset, lowest, rows.back().steps0),
      !HasFailure());
}

TEST_F(FirmwareSimFaults, AHomeSwitchOutOfReachStopsTheSeekAndTheRunSaysSo) {
  rig_test::Watchdog wd(kRunLimitS);
  // GIVEN a bench that believes its home switch 5 cm behind the start while the table's real
  // end of travel (where the emulator's switch is) lies 1 m behind it: a miswired or moved switch
  std::ifstream in(std::string(RIG_SOURCE_DIR) + "/scenarios/faults/homing_short_travel.yaml");
  std::stringstream whole;
  whole << in.rdbuf();
  std::string text = whole.str();
  const auto at = text.find("min_m: -0.05");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 12, "min_m: -1.00");
  const fs::path scen = dir_ / "far_switch.yaml";
  std::ofstream(scen) << text;
  const std::string bench =
      std::string(RIG_SOURCE_DIR) + "/tests/emulator/fixtures/homing_bench.yaml";
  const auto r = run_with_faults(dir_, {}, "--rig-config " + bench, scen.string());
  ASSERT_FALSE(r.record.is_null()) << r.output.substr(0, 2000);
  // THEN the firmware's seek gives up after 1.25 travels of the axis + 1000 steps (31000 steps
  // of the bench's 0.30 m at 80000/m), and the run ends in the homing phase, saying why
  EXPECT_EQ(r.record["outcome"], "ERROR");
  EXPECT_NE(r.reason().find("the home switch was not found"), std::string::npos) << r.reason();
  EXPECT_NE(r.reason().find("phase 'homing'"), std::string::npos) << r.reason();
  long long lowest = 0;
  for (const auto& row : r.truth) lowest = std::min(lowest, row.steps0);
  EXPECT_NEAR(static_cast<double>(lowest), -31000.0, 20.0);
  // AND nothing moved after the seek stopped: no move back, no scenario step
  EXPECT_EQ(r.final_steps(), lowest);
  rig_test::record_outcome(
      "fault", "home switch out of reach (1 m behind, the bench says 5 cm)", 1,
      fmt::format(
          "seek stopped after {} steps (bound 31000); run ERROR in phase 'homing', nothing moved "
          "after it",
          -lowest),
      !HasFailure());
}

// ------------------------------------------------------------------ stalled stepper

TEST_F(FirmwareSimFaults, AStalledStepperIsInTheEmulatorsTruthButNotSeenByTheOpenLoopHost) {
  rig_test::Watchdog wd(kRunLimitS);
  // GIVEN the motor misses every pulse for 0.5 s in the middle of the move (0.1 m/s: 4000)
  const auto r = run_with_faults(dir_, {"stall,axis=0,at=step+0.8,for=0.5"});
  ASSERT_FALSE(r.record.is_null()) << r.output.substr(0, 2000);
  const json* steps = nullptr;
  for (const auto& j : r.log)
    if (j.value("event", "") == "steps") steps = &j;
  ASSERT_TRUE(steps);
  const long long missed = (*steps)["missed"].get<long long>();
  // THEN the emulator's truth is short by exactly the pulses the motor missed
  EXPECT_NEAR(static_cast<double>(missed), 4000.0, 50.0);
  EXPECT_EQ(r.final_steps(), static_cast<long long>(kMoveSteps) - missed);
  // AND the host, with no encoder, records the firmware's count: the whole move (this is the
  // limitation the record carries; the emulator's truth is the only witness)
  EXPECT_EQ(r.record["steps"][1]["executed"]["step_count"].get<double>(), kMoveSteps);
  rig_test::record_outcome(
      "fault", "stalled stepper mid-move (0.5 s of missed pulses)", 1,
      fmt::format(
          "not detected by the host (open loop): record says {} steps, the emulator's truth {} "
          "({} missed)",
          kMoveSteps, r.final_steps(), missed),
      !HasFailure());
}

// ------------------------------------------------------------------ clock offset and jitter

TEST_F(FirmwareSimFaults, AWanderingImuCrystalIsInjectedAndTheHostsTimeBaseStaysWhole) {
  rig_test::Watchdog wd(kRunLimitS);
  // GIVEN the IMU streamer's crystal 300 ppm fast, its error wandering as a random walk of
  // 200 ppm per square root of a second (seed 7)
  constexpr double kPpm = 300.0, kJitter = 200.0;
  const auto r = run_with_faults(
      dir_, {fmt::format("clock,device=imu,ppm={},jitter_ppm={},seed=7", kPpm, kJitter)});
  ASSERT_FALSE(r.record.is_null()) << r.output.substr(0, 2000);
  // THEN the run completes
  EXPECT_NE(r.record["outcome"], "ERROR") << r.reason();
  // AND the streamer's own stamps show the crystal the fault asked for: the MPU-9250 raises
  // data-ready every 2 ms of physical time and the AVR stamps it in its micros(), so the slope of
  // t_us against the sample index over each second is 2000 us x (1 + the crystal's mean error).
  // The oracle is the crystal model with the same seed (the IMU's is seed + 1), over the same
  // physical second (t_us / (1 + error) is physical time to within 0.1 %).
  const auto cap = rig::serial::read_raw_capture(r.dir / "raw_imu.rcap");
  std::vector<std::pair<double, double>> stamps;  // (sample index unwrapped, t_us)
  double index = -1.0;
  std::uint16_t last = 0;
  for (const auto& cf : rig::serial::captured_frames(cap)) {
    const auto smp = protocols::decode_imu_sample(cf.frame);
    if (!smp) continue;
    index = index < 0.0 ? smp->sample_index
                        : index + static_cast<std::uint16_t>(smp->sample_index - last);
    last = smp->sample_index;
    stamps.emplace_back(index, static_cast<double>(smp->t_us));
  }
  ASSERT_GT(stamps.size(), 1500u);
  rig::sim::CrystalClock crystal(kPpm, kJitter, 7 + 1);
  // Physical time of each sample: data-ready every 2 ms from the first, whose time the
  // crystal's map gives from its stamp.
  crystal.device_time_at(30.0);  // draw the walk beyond the run
  const double t_first = crystal.physical_time_at(stamps.front().second * 1e-6);
  const auto slope_of = [](const std::vector<std::pair<double, double>>& xy) {  // least squares
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const auto& [x, y] : xy) sx += x, sy += y, sxx += x * x, sxy += x * y;
    const double n = static_cast<double>(xy.size());
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
  };
  double worst = 0.0, lo = 1e9, hi = -1e9;
  int windows = 0;
  constexpr std::size_t W = 500;  // one second of samples
  std::vector<double> differences;
  for (std::size_t i = 0; i + W <= stamps.size(); i += W) {
    std::vector<std::pair<double, double>> measured, model;
    for (std::size_t k = i; k < i + W; ++k) {
      const double t_phys = t_first + 0.002 * (stamps[k].first - stamps.front().first);
      measured.emplace_back(t_phys, stamps[k].second * 1e-6);
      model.emplace_back(t_phys, crystal.device_time_at(t_phys));
    }
    // the same least-squares slope of the device's time against physical time, from the
    // streamer's stamps and from the model
    const double measured_ppm = (slope_of(measured) - 1.0) * 1e6,
                 model_ppm = (slope_of(model) - 1.0) * 1e6;
    differences.push_back(measured_ppm - model_ppm);
    lo = std::min(lo, model_ppm), hi = std::max(hi, model_ppm);
    ++windows;
  }
  ASSERT_GE(windows, 3);
  // Measured: within 0.04 ppm of the model in every second. (Before the fault's text carried its
  // seed, the emulator drew another walk and this was 13-19 ppm off.)
  double mean = 0.0;
  for (double d : differences) mean += d / static_cast<double>(windows);
  for (double d : differences) worst = std::max(worst, std::abs(d - mean));
  EXPECT_LT(std::abs(mean), 1.0) << "the streamer's stamps do not follow the injected crystal";
  EXPECT_LT(worst, 1.0) << "the streamer's stamps do not wander as the injected crystal does";
  EXPECT_GT(hi - lo, 20.0) << "the crystal hardly wandered: the test proves little";
  // AND the host's time base stays whole: the recording's samples in order, none lost, over the
  // whole run. Judged in the recording's own time base (the streamer's stamps through the fit),
  // never against host seconds: an emulator slower than real time (a loaded machine, ASan)
  // sends fewer samples per host second, and that is not a loss. A lost sample is a gap of two
  // sample periods between neighbours; the crystal's wander moves a period by ppm only.
  EXPECT_EQ(r.info("imu.index_gaps"), "0");
  const auto imu = rig::io::read_csv(r.dir / "imu.csv");
  ASSERT_TRUE(imu.ok()) << imu.error().to_string();
  const auto t = imu.value().numeric_column(0).value();
  ASSERT_GT(t.size(), 1000u);
  std::vector<double> dt;
  for (std::size_t i = 1; i < t.size(); ++i) {
    ASSERT_GT(t[i], t[i - 1]) << "row " << i;
    dt.push_back(t[i] - t[i - 1]);
  }
  std::vector<double> sorted = dt;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                   sorted.end());
  const double period = sorted[sorted.size() / 2];
  const double widest = *std::max_element(dt.begin(), dt.end());
  EXPECT_LT(widest, 1.5 * period) << "a sample is missing from the recording (period " << period
                                  << " s)";
  const double end_s = r.record["steps"].back()["end_s"].get<double>();
  // (its span against the run's host-time length only while the emulator kept pace)
  const EmulatorPace pace = emulator_pace(r.info("table.clock"));
  if (pace.kept()) {
    EXPECT_GE(t.back(), end_s - 0.05) << "the recording stops before the run's last step ends";
  } else {
    std::printf("recording span not compared with the run's: %s\n", pace.text().c_str());
  }
  rig_test::record_outcome(
      "fault", fmt::format("IMU crystal {} ppm with a {} ppm/sqrt(s) random walk", kPpm, kJitter),
      1,
      fmt::format(
          "run {}; the streamer's stamps follow the crystal's wander within {:.1f} ppm over {} s "
          "(mean "
          "offset {:.1f} ppm; it ranged {:.0f}-{:.0f} ppm); {} samples in order; host fit {}",
          r.record.value("outcome", "?"), worst, windows, mean, lo, hi, t.size(),
          r.info("imu.clock")),
      !HasFailure());
}

// ------------------------------------------------------------------ limit switch

TEST_F(FirmwareSimFaults, LimitSwitchHitStopsTheAxisAtTheSwitch) {
  rig_test::Watchdog wd(kRunLimitS);
  // GIVEN a bench whose x axis has limit switches, the max one closing at +0.1 m (half way)
  const fs::path cfg = dir_ / "bench.yaml";
  std::ofstream(cfg) << "axes:\n  linear_x: {axis: 0, steps_per_m: 80000, min_m: -0.3, max_m: 0.3, "
                        "max_speed_mps: 0.2, "
                        "max_accel_mps2: 1.0, limit_switches: true}\n";
  const auto r =
      run_with_faults(dir_, {"limit,axis=0,side=max,position=0.1"}, "--rig-config " + cfg.string());
  ASSERT_FALSE(r.record.is_null()) << r.output.substr(0, 2000);
  const json* closed = r.event("limit", "closed");
  ASSERT_TRUE(closed);
  // THEN the firmware stops the axis at once (ALARM_HARD_LIMIT) and the host ends the run
  const double stop_ms = (r.last_motion_us() - (*closed)["table_us"].get<double>()) / 1e3;
  EXPECT_LT(stop_ms, 2.0);
  EXPECT_NEAR(static_cast<double>(r.final_steps()), 8000.0, 5.0);
  EXPECT_EQ(r.record["outcome"], "ERROR");
  EXPECT_NE(r.reason().find("ALARM_HARD_LIMIT"), std::string::npos) << r.reason();
  rig_test::record_outcome(
      "fault", "limit switch hit mid-move", 1,
      fmt::format(
          "firmware stopped the axis {:.1f} ms after the switch closed, {} steps (switch at "
          "8000); run ERROR with ALARM_HARD_LIMIT",
          stop_ms, r.final_steps()),
      !HasFailure());
}

// ------------------------------------------------------------------ raw capture and kill -9

TEST_F(FirmwareSimFaults, RawCaptureKeepsEveryFrameUpToAKillMinus9) {
  rig_test::Watchdog wd(kRunLimitS);
  // GIVEN a run killed with SIGKILL once its capture holds 1200 IMU samples (2.4 s of streaming)
  const pid_t pid =
      spawn_rig({"run", kScenario, "--rig", "firmware-sim", "--results", dir_.string(), "--no-db"});
  ASSERT_GT(pid, 0);
  fs::path staging;
  const bool streaming = wait_for(
      [&] {
        staging = staging_dir(dir_);
        if (staging.empty() || !fs::exists(staging / "raw_imu.rcap")) return false;
        long long n = 0;
        for (const auto& f :
             rig::serial::captured_frames(rig::serial::read_raw_capture(staging / "raw_imu.rcap")))
          n += f.frame.type == RIG_FRAME_IMU_SAMPLE;
        return n >= 1200;
      },
      60.0);
  if (!streaming) kill(-pid, SIGKILL), waitpid(pid, nullptr, 0);
  ASSERT_TRUE(streaming);
  kill(pid, SIGKILL);  // the host only: the emulator notices its stdin close and exits cleanly
  waitpid(pid, nullptr, 0);
  const fs::path log_file = staging / "emulator_faults.jsonl";
  ASSERT_TRUE(
      wait_for([&] { return fs::exists(log_file) && read_log(log_file).size() >= 9; }, 10.0));
  FaultRun em;
  em.log = read_log(log_file);
  // THEN the capture reads back whole, and every frame the IMU sent is in it, but for those
  // that were still in the pty when the host died (at most the 10 ms the emulator takes to
  // notice, about 6 frames, and what the host had not read yet)
  const auto cap = rig::serial::read_raw_capture(staging / "raw_imu.rcap");
  protocols::FrameStats st;
  const auto frames = rig::serial::captured_frames(cap, &st);
  const long long sent = (*em.summary("frames", "imu"))["frames"].get<long long>();
  const long long got = static_cast<long long>(st.frames + st.duplicates);
  EXPECT_EQ(st.crc_errors, 0u);
  EXPECT_EQ(st.lost, 0u);
  EXPECT_EQ(cap.skipped_bytes, 0u);
  EXPECT_LE(got, sent);
  EXPECT_GE(got, sent - 40) << "sent " << sent;
  long long samples = 0;
  std::optional<std::uint16_t> last;
  long long gaps = 0;
  for (const auto& f : frames)
    if (const auto s = protocols::decode_imu_sample(f.frame)) {
      if (last) gaps += static_cast<std::uint16_t>(s->sample_index - *last - 1);
      last = s->sample_index;
      ++samples;
    }
  EXPECT_EQ(gaps, 0);
  EXPECT_GE(samples, 1200);
  rig_test::record_outcome(
      "fault", "kill -9 of rig run mid-run (raw capture)", 1,
      fmt::format(
          "capture read back: {} records, torn tail {} B; {} of {} IMU frames sent are in it "
          "({} in flight at the kill), 0 CRC errors, 0 sample gaps",
          cap.records.size(), cap.torn_tail_bytes, got, sent, sent - got),
      !HasFailure());
}

// ------------------------------------------------------------------ slow and stalled disk

/// One "key N" field of the rig's capture statistics ("records 12 bytes 340 ...").
double capture_field(const std::string& stats, const std::string& key) {
  const auto k = stats.find(key + " ");
  return k == std::string::npos ? -1.0 : std::stod(stats.substr(k + key.size() + 1));
}

TEST_F(FirmwareSimFaults, ASlowDiskDelaysTheRawCaptureButTheRunAndEveryFrameGoOn) {
  rig_test::Watchdog wd(kRunLimitS);
  // GIVEN a disk on which every write of the raw captures takes 300 ms (a USB stick, a busy
  // network share), for the whole run
  const auto r = run_with_faults(dir_, {"disk,delay_ms=300"});
  ASSERT_FALSE(r.record.is_null()) << r.output.substr(0, 2000);
  // THEN the run completes: the link's thread never waits for the disk (its heartbeats and
  // reads go on), the records queue meanwhile
  EXPECT_NE(r.record["outcome"], "ERROR") << r.reason();
  const std::string cap_stats = r.info("imu.capture");
  EXPECT_GE(capture_field(cap_stats, "max_write_ms"), 300.0) << cap_stats;
  EXPECT_GE(capture_field(cap_stats, "max_backlog_ms"), 300.0) << cap_stats;
  EXPECT_LT(capture_field(cap_stats, "max_backlog_ms"), 2000.0) << cap_stats;  // within the bound
  // AND every frame the host received is in the capture, in order, none damaged
  const std::string imu = r.info("imu.link");
  const auto cap = rig::serial::read_raw_capture(r.dir / "raw_imu.rcap");
  protocols::FrameStats st;
  rig::serial::captured_frames(cap, &st);
  EXPECT_EQ(static_cast<long long>(st.frames), link_field(imu, "frames")) << imu;
  EXPECT_EQ(st.crc_errors, 0u);
  EXPECT_EQ(cap.skipped_bytes, 0u);
  EXPECT_EQ(cap.torn_tail_bytes, 0u);
  rig_test::record_outcome(
      "fault", "slow disk (300 ms per write of the raw capture)", 1,
      fmt::format(
          "run {}; capture {} writes, backlog up to {:.0f} ms (bound 2000); {} of {} IMU frames "
          "received are in it",
          r.record["outcome"].get<std::string>(), capture_field(cap_stats, "writes"),
          capture_field(cap_stats, "max_backlog_ms"), st.frames, link_field(imu, "frames")),
      !HasFailure());
}

TEST_F(FirmwareSimFaults, AStalledDiskStopsTheTableAndTheCaptureKeepsEveryFrame) {
  rig_test::Watchdog wd(kRunLimitS);
  // GIVEN a disk that stops taking writes for 10 s, 0.8 s after the captures open (in the
  // opening rest, after the handshake): the 2 s bound then falls in the move
  const auto r = run_with_faults(dir_, {"disk,delay_ms=10000,at=0.8"});
  ASSERT_FALSE(r.record.is_null()) << r.output.substr(0, 2000);
  // THEN once no write has returned for 2 s the capture fails, the link with it, and the
  // host stops the table with ESTOP: the run does not go on unrecorded
  EXPECT_EQ(r.record["outcome"], "ERROR");
  EXPECT_NE(r.reason().find("the disk has taken none of the last"), std::string::npos)
      << r.reason();
  EXPECT_NE(r.reason().find("ESTOP sent to the table"), std::string::npos) << r.reason();
  EXPECT_LT(r.final_steps(), kMoveSteps);
  // AND the capture, written once the disk came back (the host waits for it before it ends),
  // holds every frame the host received, none damaged
  const auto cap = rig::serial::read_raw_capture(r.dir / "raw_imu.rcap");
  protocols::FrameStats st;
  rig::serial::captured_frames(cap, &st);
  const std::string imu = r.info("imu.link");
  EXPECT_GE(static_cast<long long>(st.frames), link_field(imu, "frames")) << imu;
  EXPECT_GT(st.frames, 250u);  // 0.5 s of streaming at least
  EXPECT_EQ(st.crc_errors, 0u);
  EXPECT_EQ(cap.skipped_bytes, 0u);
  rig_test::record_outcome(
      "fault", "disk stalled for 10 s mid-run", 1,
      fmt::format(
          "run ERROR after the 2 s backlog bound ('{}'); ESTOP sent; table stopped at {} of {} "
          "steps; capture holds {} IMU frames, 0 damaged",
          r.reason().substr(0, 70), r.final_steps(), kMoveSteps, st.frames),
      !HasFailure());
}

// ------------------------------------------------------------------ campaign

TEST_F(FirmwareSimFaults, ACampaignGoesOnToTheNextRepetitionAfterADeviceFault) {
  rig_test::Watchdog wd(2 * kRunLimitS);
  // GIVEN a scenario whose repetition 0 loses its IMU mid-move
  const std::string scen =
      std::string(RIG_SOURCE_DIR) + "/scenarios/faults/imu_unplug_first_repetition.yaml";
  const std::string cmd = fmt::format(
      "timeout -s KILL {:.0f} {} campaign {} --rig firmware-sim --repetitions 2 --output {} "
      "--no-db > /dev/null 2>&1",
      2 * kRunLimitS, RIG_BINARY, scen, (dir_ / "c").string());
  const int rc = std::system(cmd.c_str());
  (void)rc;
  // THEN both repetitions ran: 0 ended in ERROR with its reason, 1 passed
  std::ifstream in(dir_ / "c" / "campaign.json");
  ASSERT_TRUE(in) << "no campaign.json";
  const json manifest = json::parse(in);
  std::map<int, std::string> outcome;
  for (const auto& run : manifest["runs"])
    outcome[run["repetition"].get<int>()] = run["outcome"].get<std::string>();
  EXPECT_EQ(outcome[0], "ERROR");
  EXPECT_EQ(outcome[1], "PASS");
  rig_test::record_outcome(
      "fault", "device fault in one repetition of a campaign", 1,
      fmt::format("repetition 0 {}, repetition 1 {}: the campaign went on", outcome[0], outcome[1]),
      !HasFailure());
}

}  // namespace
