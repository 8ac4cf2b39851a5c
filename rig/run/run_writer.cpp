#include "rig/run/run_writer.h"

#include <fmt/compile.h>
#include <fmt/core.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string_view>

#include "hikz/rotation.h"

namespace rig::run {

std::uintmax_t estimated_run_bytes(double imu_samples, double mag_samples, std::size_t algorithms) {
  // Bytes per row measured on scenarios/thesis/exp1_x_plus.yaml: imu.csv 132, truth.csv 51,
  // estimates_*.csv 222, mag.csv 63; a raw capture record per frame about 45 (serial rigs).
  const double per_imu = 132.0 + 51.0 + 222.0 * static_cast<double>(algorithms) + 45.0;
  const double per_mag = 63.0 + 35.0;
  const double bytes =
      1.5 * (imu_samples * per_imu + mag_samples * per_mag) + 256.0 * 1024.0;  // + record, logs
  return static_cast<std::uintmax_t>(bytes);
}

void format_estimates_csv(io::TextSink& out, std::span<const hikz::Estimate> track) {
  out.buf += "t,px,py,pz,vx,vy,vz,qw,qx,qy,qz,roll,pitch,yaw";
  for (const char* n : hikz::kFlagNames) (out.buf += ',') += n;
  out.buf += '\n';
  for (const auto& e : track) {
    fmt::format_to(std::back_inserter(out.buf),
                   FMT_COMPILE("{:.6f},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.12g},{:.12g},{:"
                               ".12g},{:.12g},{:.9g},{:.9g},{:.9g}"),
                   e.t_s, e.p_n.x(), e.p_n.y(), e.p_n.z(), e.v_n.x(), e.v_n.y(), e.v_n.z(),
                   e.q_nb.w(), e.q_nb.x(), e.q_nb.y(), e.q_nb.z(), e.rpy.x(), e.rpy.y(), e.rpy.z());
    for (int b = 0; b < hikz::kFlagCount; ++b) out.buf += (e.flags & (1u << b)) ? ",1" : ",0";
    out.buf += '\n';
    out.spill();
  }
}

void format_imu_csv(io::TextSink& out, std::span<const hikz::ImuSample> imu) {
  out.buf += "t,fx,fy,fz,wx,wy,wz\n";
  for (const auto& s : imu) {
    fmt::format_to(std::back_inserter(out.buf), FMT_COMPILE("{},{},{},{},{},{},{}\n"), s.t_s,
                   s.specific_force_b.x(), s.specific_force_b.y(), s.specific_force_b.z(),
                   s.omega_b.x(), s.omega_b.y(), s.omega_b.z());
    out.spill();
  }
}

void format_mag_csv(io::TextSink& out, std::span<const hikz::MagSample> mag) {
  out.buf += "t,mx,my,mz\n";
  for (const auto& s : mag) {
    fmt::format_to(std::back_inserter(out.buf), FMT_COMPILE("{},{},{},{}\n"), s.t_s, s.m_b.x(),
                   s.m_b.y(), s.m_b.z());
    out.spill();
  }
}

void format_truth_csv(io::TextSink& out, std::span<const hikz::MotionState> truth) {
  out.buf += "t,px,py,pz,vx,vy,vz,ax,ay,az,qw,qx,qy,qz,roll,pitch,yaw\n";
  for (const auto& m : truth) {
    const hikz::Vec3 rpy = hikz::euler_from_quat(m.q_nb);
    fmt::format_to(std::back_inserter(out.buf),
                   FMT_COMPILE("{:.6f},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:."
                               "9g},{:.12g},{:.12g},{:.12g},{:.12g},{:.9g},{:.9g},{:.9g}\n"),
                   m.t_s, m.p_n.x(), m.p_n.y(), m.p_n.z(), m.v_n.x(), m.v_n.y(), m.v_n.z(),
                   m.a_n.x(), m.a_n.y(), m.a_n.z(), m.q_nb.w(), m.q_nb.x(), m.q_nb.y(), m.q_nb.z(),
                   rpy.x(), rpy.y(), rpy.z());
    out.spill();
  }
}

std::string estimates_csv(std::span<const hikz::Estimate> track) {
  io::TextSink s;
  format_estimates_csv(s, track);
  return std::move(s.buf);
}

std::string imu_csv(const Recording& r) {
  io::TextSink s;
  format_imu_csv(s, r.imu);
  return std::move(s.buf);
}

std::string mag_csv(const Recording& r) {
  io::TextSink s;
  format_mag_csv(s, r.mag);
  return std::move(s.buf);
}

std::string truth_csv(const Recording& r) {
  io::TextSink s;
  format_truth_csv(s, r.truth);
  return std::move(s.buf);
}

std::string utc_now_iso8601() {
  const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string make_run_id(const std::filesystem::path& dir, const std::string& scenario,
                        int repetition, std::uint64_t seed) {
  if (!io::is_safe_path_component(scenario)) {
    throw std::invalid_argument(
        "scenario name '" + scenario +
        "' cannot name a results folder (letters, digits, '_', '-', '.' only)");
  }
  const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  const std::string base = fmt::format("{}-{}-r{}-s{}", stamp, scenario, repetition, seed);
  std::string id = base;
  for (int k = 2;
       std::filesystem::exists(dir / id) || std::filesystem::exists(dir / staging_dir_name(id));
       ++k)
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
