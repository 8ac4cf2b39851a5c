#include "rig/serial/firmware_sim_rig.h"

#include <fcntl.h>
#include <fmt/core.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

extern char** environ;

// GCC 12 reports -Wrestrict inside libstdc++'s char_traits for std::string concatenation
// (GCC bug 105329), a false positive.
#pragma GCC diagnostic ignored "-Wrestrict"

namespace rig::serial {

namespace fs = std::filesystem;

namespace {
fs::path self_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : exe.parent_path();
}

/// The emulator child: terminated (SIGTERM, then SIGKILL after 2 s) when it goes out of scope.
class Child {
 public:
  Child(const std::vector<std::string>& argv) {
    // stdout: the port line; stdin: a pipe this process holds open, so the emulator also ends
    // when this process dies without stopping it (it exits on end of input).
    int fds[2], in[2];
    if (pipe(fds) != 0) throw RigError("cannot create a pipe for the emulator");
    if (pipe(in) != 0) {
      close(fds[0]), close(fds[1]);
      throw RigError("cannot create a pipe for the emulator");
    }
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&fa, in[0], STDIN_FILENO);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    posix_spawn_file_actions_addclose(&fa, in[1]);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    // Its own process group: a terminal's Ctrl-C reaches the host only, as it would with real
    // boards, and the host stops the tables (run::StopRequest); the emulated hardware does not
    // vanish under it.
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attr, 0);
    const int rc = posix_spawn(&pid_, argv[0].c_str(), &fa, &attr, args.data(), environ);
    posix_spawnattr_destroy(&attr);
    posix_spawn_file_actions_destroy(&fa);
    close(fds[1]);
    close(in[0]);
    in_ = in[1];
    if (rc != 0) {
      close(fds[0]);
      close(in_), in_ = -1;
      throw RigError(fmt::format("cannot start the emulator {}: {}", argv[0], std::strerror(rc)));
    }
    out_ = fds[0];
  }
  ~Child() { stop(); }
  /// The first line on its standard output, waiting at most timeout_s.
  std::string first_line(double timeout_s) {
    std::string line;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (line.find('\n') == std::string::npos) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                            end - std::chrono::steady_clock::now())
                            .count();
      if (left <= 0)
        throw RigError(fmt::format("the emulator printed no port line within {:.0f} s (got '{}')",
                                   timeout_s, line));
      pollfd p{out_, POLLIN, 0};
      if (poll(&p, 1, static_cast<int>(left)) <= 0) continue;
      char buf[256];
      const ssize_t n = read(out_, buf, sizeof buf);
      if (n <= 0) {
        int status = 0;
        waitpid(pid_, &status, WNOHANG);
        throw RigError(fmt::format(
            "the emulator exited before printing its ports (output so far: '{}')", line));
      }
      line.append(buf, static_cast<std::size_t>(n));
    }
    return line.substr(0, line.find('\n'));
  }
  void stop() {
    if (pid_ <= 0) {
      if (in_ >= 0) close(in_), in_ = -1;
      return;
    }
    kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 200; ++i) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
      pid_ = -1;
    }
    if (out_ >= 0) close(out_), out_ = -1;
    if (in_ >= 0) close(in_), in_ = -1;
  }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
  int in_ = -1;
};
}  // namespace

std::pair<std::string, std::string> parse_emulator_ports(const std::string& line) {
  try {
    const auto j = nlohmann::json::parse(line);
    return {j.at("table_port").get<std::string>(), j.at("imu_port").get<std::string>()};
  } catch (const std::exception& e) {
    throw RigError(fmt::format(
        "the emulator's first line is not {{\"table_port\":...,\"imu_port\":...}}: '{}' ({})", line,
        e.what()));
  }
}

fs::path FirmwareSimRig::find_emulator() const {
  std::vector<fs::path> tried;
  if (!o_.emulator.empty()) tried.push_back(o_.emulator);
  if (const char* e = std::getenv("RIG_FIRMWARE_SIM")) tried.emplace_back(e);
  tried.push_back(self_dir() / "rig-firmware-sim");
  tried.push_back(self_dir() / "emulator" / "rig-firmware-sim");  // the build tree
  for (const auto& p : tried)
    if (fs::exists(p)) return p;
  std::string list;
  for (const auto& p : tried) list.append(" ").append(p.string());
  throw RigError("rig-firmware-sim not found (tried:" + list +
                 "); build it (see docs/serial.md) or set RIG_FIRMWARE_SIM");
}

fs::path FirmwareSimRig::find_elf(const std::string& name) const {
  std::vector<fs::path> dirs;
  if (!o_.firmware_dir.empty()) dirs.push_back(o_.firmware_dir);
  if (const char* e = std::getenv("RIG_FIRMWARE_DIR")) dirs.emplace_back(e);
  const fs::path d = self_dir();
  for (const auto& rel : std::vector<std::string>{"firmware", "../firmware", "firmware/" + name,
                                                  "../firmware/" + name})
    dirs.push_back(d / rel);
  dirs.push_back(d);
  for (const auto& dir : dirs)
    if (fs::exists(dir / (name + ".elf"))) return dir / (name + ".elf");
  std::string list;
  for (const auto& p : dirs) list.append(" ").append((p / (name + ".elf")).string());
  throw RigError(name + ".elf not found (tried:" + list +
                 "); configure with -DBUILD_FIRMWARE=ON or set RIG_FIRMWARE_DIR");
}

std::vector<hikz::MotionState> read_truth_csv(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw RigError(fmt::format("{}: cannot read the emulator's truth file", file.string()));
  std::string header;
  std::getline(in, header);
  std::map<std::string, std::size_t> col;
  {
    std::stringstream ss(header);
    std::string name;
    for (std::size_t i = 0; std::getline(ss, name, ','); ++i) {
      while (!name.empty() && (name.back() == '\r' || name.back() == ' ')) name.pop_back();
      col[name] = i;
    }
  }
  // rig-firmware-sim writes t_us (the table controller's microseconds) and SI names with frames
  // (p_n_x_m, ...); truth.csv-style names (t in s, px, ...) are accepted too.
  const bool micro = col.count("t_us") > 0;
  const std::string tcol = micro ? "t_us" : (col.count("t") ? "t" : "t_s");
  const bool framed = col.count("p_n_x_m") > 0;
  if (!col.count(tcol) || !(framed || col.count("px")))
    throw RigError(
        fmt::format("{}:1:1: error: the truth file needs a time column (t_us, t or t_s) and "
                    "positions (p_n_x_m or px)",
                    file.string()));
  std::vector<hikz::MotionState> out;
  std::string line;
  for (int ln = 2; std::getline(in, line); ++ln) {
    if (line.empty()) continue;
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      try {
        v.push_back(std::stod(cell));
      } catch (const std::exception&) {
        throw RigError(fmt::format("{}:{}:{}: error: '{}' is not a number", file.string(), ln,
                                   v.size() + 1, cell));
      }
    }
    auto get = [&](const char* name, double def) {
      const auto it = col.find(name);
      return it != col.end() && it->second < v.size() ? v[it->second] : def;
    };
    hikz::MotionState m;
    auto pick = [&](const char* with_frame, const char* plain, double def) {
      return framed ? get(with_frame, def) : get(plain, def);
    };
    m.t_s = get(tcol.c_str(), 0.0) * (micro ? 1e-6 : 1.0);
    m.p_n = {pick("p_n_x_m", "px", 0), pick("p_n_y_m", "py", 0), pick("p_n_z_m", "pz", 0)};
    m.v_n = {pick("v_n_x_mps", "vx", 0), pick("v_n_y_mps", "vy", 0), pick("v_n_z_mps", "vz", 0)};
    m.a_n = {pick("a_n_x_mps2", "ax", 0), pick("a_n_y_mps2", "ay", 0), pick("a_n_z_mps2", "az", 0)};
    m.q_nb = hikz::Quat(pick("q_nb_w", "qw", 1), pick("q_nb_x", "qx", 0), pick("q_nb_y", "qy", 0),
                        pick("q_nb_z", "qz", 0))
                 .normalized();
    m.omega_nb_b = {get("omega_nb_b_x_radps", 0), get("omega_nb_b_y_radps", 0),
                    get("omega_nb_b_z_radps", 0)};
    out.push_back(m);
  }
  return out;
}

RunRecording FirmwareSimRig::execute(const scenario::Scenario& sc, std::uint64_t seed) {
  const fs::path emu = find_emulator();
  const fs::path table_elf = find_elf("table_controller"), imu_elf = find_elf("imu_streamer");
  if (sc.file.empty())
    throw RigError(
        "the firmware-sim rig passes the scenario file to the emulator: load it from a file");
  // With a run folder the emulator's truth and fault log stay beside the run's files (the
  // emulator's own account of what happened: steps, faults); else a temporary truth file.
  const bool keep = !run_folder_.empty();
  const fs::path truth =
      keep ? run_folder_ / kEmulatorTruthName
           : fs::temp_directory_path() / fmt::format("rig-truth-{}-{}.csv", getpid(), seed);
  std::vector<std::string> argv{emu.string(),  "--table-elf",    table_elf.string(),
                                "--imu-elf",   imu_elf.string(), "--scenario",
                                sc.file,       "--seed",         std::to_string(seed),
                                "--truth-out", truth.string()};
  if (keep)
    argv.insert(argv.end(), {"--fault-log", (run_folder_ / kEmulatorFaultLogName).string()});
  // The scenario's faults for this repetition (seed = scenario seed + repetition), then the
  // command line's.
  // A disk fault is the host's (its raw capture); the emulator gets the others.
  std::string faults;
  std::vector<scenario::FaultSpec> disk_faults;
  auto add_fault = [&](const scenario::FaultSpec& f) {
    if (f.kind == scenario::FaultKind::kDisk)
      disk_faults.push_back(f);
    else
      argv.insert(argv.end(), {"--fault", f.text()});
    faults += (faults.empty() ? "" : "; ") + f.text();
  };
  const auto repetition = static_cast<int>(seed - sc.seed);
  for (const auto& f : sc.faults)
    if (!f.repetition || *f.repetition == repetition) add_fault(f);
  for (const auto& f : o_.faults) add_fault(f);
  Child child(argv);
  const auto [table_port, imu_port] = parse_emulator_ports(child.first_line(o_.startup_timeout_s));
  SerialRigOptions so;
  so.kind = kind();
  so.table_port = table_port;
  so.imu_port = imu_port;
  so.rig_config = o_.rig_config;
  if (sc.tables.shaker.present) {
    so.shaker_truth = [&child, truth, keep] {
      child.stop();  // the emulator writes and closes its truth file when it ends
      std::error_code ec;
      if (!fs::exists(truth, ec)) return std::vector<hikz::MotionState>{};
      auto t = read_truth_csv(truth);
      if (!keep) fs::remove(truth, ec);
      return t;
    };
  }
  so.run_folder = run_folder_;
  // The emulated world runs on the emulated clock, which is the table controller's.
  so.time_reference = protocols::TimeReference::kTableController;
  so.disk_faults = std::move(disk_faults);
  if (!faults.empty()) so.extra_info["faults"] = faults;
  std::string cmd;
  for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + a;
  so.extra_info["emulator"] = cmd;
  SerialRig rig(so);
  try {
    return rig.execute(sc, seed);
  } catch (const RigError&) {
    // The bench does not switch off when the host gives up: the emulated tables run on for
    // o_.after_fault_s of their own time, so that the emulator's truth shows how they came to
    // rest (a table the host could not reach stops by its dead-man, 1 s after the host's last
    // byte).
    wait_emulated(truth, o_.after_fault_s, 10.0 * o_.after_fault_s + 5.0);
    throw;
  }
}

double last_truth_time_s(const fs::path& file) {
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) return -1.0;
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 4096);
  in.seekg(from);
  std::string tail(static_cast<std::size_t>(size - from), '\0');
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  const auto end = tail.rfind('\n');
  if (end == std::string::npos || end == 0) return -1.0;
  const auto begin = tail.rfind('\n', end - 1);
  const std::string line = tail.substr(begin == std::string::npos ? 0 : begin + 1,
                                       end - (begin == std::string::npos ? 0 : begin + 1));
  try {
    return std::stod(line.substr(0, line.find(','))) * 1e-6;
  } catch (const std::exception&) {
    return -1.0;
  }
}

void wait_emulated(const fs::path& truth, double emulated_s, double wall_timeout_s) {
  const double from = last_truth_time_s(truth);
  if (from < 0.0) return;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(wall_timeout_s);
  while (std::chrono::steady_clock::now() < end && last_truth_time_s(truth) < from + emulated_s)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

}  // namespace rig::serial
