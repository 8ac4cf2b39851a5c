#include "rig/run/run_writer.h"

#include <fmt/compile.h>
#include <fmt/core.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string_view>
#include <unistd.h>

#include "hikz/rotation.h"

namespace rig::run {

void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  std::string tmp_name = path.filename().string();
  tmp_name.insert(0, 1, '.');
  tmp_name.append(fmt::format(".tmp{}", ::getpid()));
  const auto tmp = path.parent_path() / tmp_name;
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error("cannot write " + tmp.string());
    f.write(text.data(), static_cast<std::streamsize>(text.size()));
    f.flush();
    if (!f) throw std::runtime_error("write failed: " + tmp.string() + " (disk full?)");
  }
  std::filesystem::rename(tmp, path);
}

std::string estimates_csv(const std::vector<hikz::Estimate>& track) {
  std::string out = "t,px,py,pz,vx,vy,vz,qw,qx,qy,qz,roll,pitch,yaw";
  for (const char* n : hikz::kFlagNames) out += std::string(",") + n;
  out += "\n";
  out.reserve(track.size() * 200);
  for (const auto& e : track) {
    fmt::format_to(std::back_inserter(out), FMT_COMPILE("{:.6f},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.12g},{:.12g},{:.12g},{:.12g},{:.9g},{:.9g},{:.9g}"),
                       e.t_s, e.p_n.x(), e.p_n.y(), e.p_n.z(), e.v_n.x(), e.v_n.y(), e.v_n.z(), e.q_nb.w(),
                       e.q_nb.x(), e.q_nb.y(), e.q_nb.z(), e.rpy.x(), e.rpy.y(), e.rpy.z());
    for (int b = 0; b < hikz::kFlagCount; ++b) out += (e.flags & (1u << b)) ? ",1" : ",0";
    out += "\n";
  }
  return out;
}

std::string imu_csv(const Recording& r) {
  std::string out = "t,fx,fy,fz,wx,wy,wz\n";
  for (const auto& s : r.imu)
    fmt::format_to(std::back_inserter(out), FMT_COMPILE("{},{},{},{},{},{},{}\n"), s.t_s, s.specific_force_b.x(),
                       s.specific_force_b.y(), s.specific_force_b.z(), s.omega_b.x(), s.omega_b.y(), s.omega_b.z());
  return out;
}

std::string mag_csv(const Recording& r) {
  std::string out = "t,mx,my,mz\n";
  for (const auto& s : r.mag) fmt::format_to(std::back_inserter(out), FMT_COMPILE("{},{},{},{}\n"), s.t_s, s.m_b.x(), s.m_b.y(), s.m_b.z());
  return out;
}

std::string truth_csv(const Recording& r) {
  std::string out = "t,px,py,pz,vx,vy,vz,ax,ay,az,qw,qx,qy,qz,roll,pitch,yaw\n";
  for (const auto& m : r.truth) {
    const hikz::Vec3 rpy = hikz::euler_from_quat(m.q_nb);
    fmt::format_to(std::back_inserter(out), FMT_COMPILE("{:.6f},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.12g},{:.12g},{:.12g},{:.12g},{:.9g},{:.9g},{:.9g}\n"),
                       m.t_s, m.p_n.x(), m.p_n.y(), m.p_n.z(), m.v_n.x(), m.v_n.y(), m.v_n.z(), m.a_n.x(),
                       m.a_n.y(), m.a_n.z(), m.q_nb.w(), m.q_nb.x(), m.q_nb.y(), m.q_nb.z(), rpy.x(), rpy.y(), rpy.z());
  }
  return out;
}

std::string utc_now_iso8601() {
  const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

bool is_safe_path_component(const std::string& name) {
  if (name.empty() || name == "." || name == ".." || name.size() > 128) return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

std::string make_run_id(const std::filesystem::path& dir, const std::string& scenario, int repetition,
                        std::uint64_t seed) {
  if (!is_safe_path_component(scenario)) {
    throw std::invalid_argument("scenario name '" + scenario +
                                "' cannot name a results folder (letters, digits, '_', '-', '.' only)");
  }
  const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  const std::string base = fmt::format("{}-{}-r{}-s{}", stamp, scenario, repetition, seed);
  std::string id = base;
  for (int k = 2; std::filesystem::exists(dir / id) || std::filesystem::exists(dir / staging_dir_name(id)); ++k)
    id = base + "-" + std::to_string(k);
  return id;
}

std::string staging_dir_name(const std::string& run_id) { return "." + run_id + ".partial"; }

bool is_staging_dir_name(const std::string& name) {
  constexpr std::string_view suffix = ".partial";
  return name.size() > suffix.size() + 1 && name.front() == '.' &&
         name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace rig::run
