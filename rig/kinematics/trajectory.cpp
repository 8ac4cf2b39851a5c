#include "rig/kinematics/trajectory.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rig::kinematics {

namespace {
constexpr double kPi = std::numbers::pi;

struct SineState {
  double x, v, a;
};

// x(t) = A w(t) sin(W t) with w a raised-cosine ramp over [0, r] and [T - r, T].
SineState sine_at(const Segment& s, double t) {
  const double W = 2.0 * kPi * s.frequency_hz, A = s.amplitude_m, T = s.duration_s, r = s.ramp_s;
  double w = 1.0, wd = 0.0, wdd = 0.0;
  auto ramp = [&](double u, double sign) {  // u in [0, r]: w = (1 - cos(pi u / r)) / 2
    const double k = kPi / r;
    w = (1.0 - std::cos(k * u)) / 2.0;
    wd = sign * k * std::sin(k * u) / 2.0;
    wdd = k * k * std::cos(k * u) / 2.0;
  };
  if (r > 0 && t < r)
    ramp(t, 1.0);
  else if (r > 0 && t > T - r)
    ramp(T - t, -1.0);
  const double sn = std::sin(W * t), cs = std::cos(W * t);
  return {A * w * sn, A * (wd * sn + w * W * cs),
          A * (wdd * sn + 2.0 * wd * W * cs - w * W * W * sn)};
}
}  // namespace

Segment& Trajectory::append(Segment s) {
  s.start_s = duration();
  s.p0_n = end_position();
  s.yaw0_rad = end_yaw();
  s.tilt0_rad = end_tilt();
  segments_.push_back(std::move(s));
  return segments_.back();
}

Vec3 Trajectory::end_position() const {
  if (segments_.empty()) return Vec3::Zero();
  const Segment& s = segments_.back();
  Vec3 p = s.p0_n;
  if (s.translation) p += s.direction_n * s.translation->distance();
  if (s.kind == SegmentKind::kSampled) {
    p += Quat(Eigen::AngleAxisd(s.yaw0_rad, Vec3::UnitZ())) * s.samples.back().p_n;
  }
  return p;  // a sine dwell ends where it started
}

double Trajectory::end_yaw() const {
  if (segments_.empty()) return heading_rad_;
  const Segment& s = segments_.back();
  return s.yaw0_rad + (s.rotation ? s.rotation->distance() : 0.0);
}

Vec3 Trajectory::end_tilt() const {
  if (segments_.empty()) return Vec3::Zero();
  const Segment& s = segments_.back();
  return s.tilt ? s.tilt_end_rad : s.tilt0_rad;
}

double Trajectory::duration() const {
  return segments_.empty() ? 0.0 : segments_.back().start_s + segments_.back().duration_s;
}

Trajectory& Trajectory::rest(double d, std::string label) {
  if (!(d >= 0)) throw std::invalid_argument("rest duration must be >= 0");
  Segment s;
  s.kind = SegmentKind::kRest;
  s.label = std::move(label);
  s.duration_s = d;
  append(std::move(s));
  return *this;
}

Trajectory& Trajectory::move(const Vec3& dir, double dist, double v, double a, ProfileShape shape,
                             std::string label) {
  Segment s;
  s.kind = SegmentKind::kMotion;
  s.label = std::move(label);
  s.direction_n = dir.normalized();
  s.translation.emplace(dist, v, a, shape);
  s.duration_s = s.translation->duration();
  append(std::move(s));
  return *this;
}

Trajectory& Trajectory::turn(double angle, double w, double alpha, ProfileShape shape,
                             std::string label) {
  Segment s;
  s.kind = SegmentKind::kMotion;
  s.label = std::move(label);
  s.rotation.emplace(angle, w, alpha, shape);
  s.duration_s = s.rotation->duration();
  append(std::move(s));
  return *this;
}

Trajectory& Trajectory::move_turn(const Vec3& dir, double dist, double v, double a, double angle,
                                  double w, double alpha, ProfileShape shape, std::string label) {
  Segment s;
  s.kind = SegmentKind::kMotion;
  s.label = std::move(label);
  s.direction_n = dir.normalized();
  s.translation.emplace(dist, v, a, shape);
  s.rotation.emplace(angle, w, alpha, shape);
  s.duration_s = std::max(s.translation->duration(), s.rotation->duration());
  append(std::move(s));
  return *this;
}

Trajectory& Trajectory::tilt(double roll, double pitch, double w, double alpha, ProfileShape shape,
                             std::string label) {
  const Vec3 from = end_tilt(), to(roll, pitch, 0.0);
  const double angle = std::max(std::abs(to.x() - from.x()), std::abs(to.y() - from.y()));
  Segment s;
  s.kind = SegmentKind::kMotion;
  s.label = std::move(label);
  s.tilt_end_rad = to;
  if (angle > 0.0) {
    // A unit profile whose speed and acceleration limits map to the larger of the two angles.
    s.tilt.emplace(1.0, w / angle, alpha / angle, shape);
    s.duration_s = s.tilt->duration();
  }
  append(std::move(s));
  return *this;
}

Trajectory& Trajectory::sampled(std::vector<hikz::MotionState> samples, std::string label) {
  if (samples.size() < 2) throw std::invalid_argument("a sampled segment needs at least 2 samples");
  Segment s;
  s.kind = SegmentKind::kSampled;
  s.label = std::move(label);
  s.duration_s = samples.back().t_s - samples.front().t_s;
  const double t0 = samples.front().t_s;
  for (auto& m : samples) m.t_s -= t0;
  s.samples = std::move(samples);
  append(std::move(s));
  return *this;
}

Trajectory& Trajectory::sine(const Vec3& axis, double f, double amplitude, double cycles,
                             double ramp, std::string label) {
  if (!(f > 0) || !(cycles > 0))
    throw std::invalid_argument("sine needs frequency > 0 and cycles > 0");
  Segment s;
  s.kind = SegmentKind::kSine;
  s.label = std::move(label);
  s.sine_axis_n = axis.normalized();
  s.frequency_hz = f;
  s.amplitude_m = amplitude;
  s.duration_s = cycles / f;
  s.ramp_s = std::min(ramp, s.duration_s / 2.0);
  append(std::move(s));
  return *this;
}

hikz::MotionState Trajectory::at(double t) const {
  hikz::MotionState m;
  m.t_s = t;
  const Segment* seg = nullptr;
  for (const auto& s : segments_) {
    if (t >= s.start_s) seg = &s;
  }
  double yaw = heading_rad_, yaw_rate = 0.0;
  Vec3 tilt = Vec3::Zero(), tilt_rate = Vec3::Zero();
  if (seg) {
    const double u = std::min(t - seg->start_s, seg->duration_s);
    m.p_n = seg->p0_n;
    yaw = seg->yaw0_rad;
    tilt = seg->tilt0_rad;
    if (seg->tilt) {
      const ProfileSample r = seg->tilt->at(u);
      tilt = seg->tilt0_rad + (seg->tilt_end_rad - seg->tilt0_rad) * r.s;
      if (t - seg->start_s < seg->duration_s)
        tilt_rate = (seg->tilt_end_rad - seg->tilt0_rad) * r.v;
    }
    if (seg->translation) {
      const ProfileSample p = seg->translation->at(u);
      m.p_n += seg->direction_n * p.s;
      if (t - seg->start_s < seg->duration_s) {
        m.v_n = seg->direction_n * p.v;
        m.a_n = seg->direction_n * p.a;
      }
    }
    if (seg->rotation) {
      const ProfileSample r = seg->rotation->at(u);
      yaw += r.s;
      if (t - seg->start_s < seg->duration_s) yaw_rate = r.v;
    }
    if (seg->kind == SegmentKind::kSampled) {
      const auto& v = seg->samples;
      const double step = v[1].t_s;  // even sampling from 0
      const auto i = std::min(static_cast<std::size_t>(u / step), v.size() - 2);
      const double w = std::clamp((u - v[i].t_s) / step, 0.0, 1.0);
      // The samples are the platform's motion in the table frame (x the shaking axis): rotate
      // them by the table's heading and mount the IMU on them like on any other table.
      const Quat q_heading(Eigen::AngleAxisd(seg->yaw0_rad, Vec3::UnitZ()));
      m.p_n += q_heading * ((1.0 - w) * v[i].p_n + w * v[i + 1].p_n);
      m.v_n = q_heading * ((1.0 - w) * v[i].v_n + w * v[i + 1].v_n);
      m.a_n = q_heading * ((1.0 - w) * v[i].a_n + w * v[i + 1].a_n);
      m.q_nb = (q_heading * v[i].q_nb.slerp(w, v[i + 1].q_nb) * q_pb_).normalized();
      m.omega_nb_b = q_pb_.conjugate() * ((1.0 - w) * v[i].omega_nb_b + w * v[i + 1].omega_nb_b);
      if (t - seg->start_s >= seg->duration_s) m.v_n = m.a_n = m.omega_nb_b = Vec3::Zero();
      return m;
    }
    if (seg->kind == SegmentKind::kSine && t - seg->start_s < seg->duration_s) {
      const SineState x = sine_at(*seg, u);
      m.p_n += seg->sine_axis_n * x.x;
      m.v_n = seg->sine_axis_n * x.v;
      m.a_n = seg->sine_axis_n * x.a;
    }
  }
  // Platform attitude C_np = Rz(yaw) Ry(pitch) Rx(roll): the rotary plate turns about the
  // vertical, the tilt stage tilts under it. Its rate in p from the ZYX Euler rates (exact).
  const double r = tilt.x(), p = tilt.y();
  const Quat q_np = Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ())) *
                    Quat(Eigen::AngleAxisd(p, Vec3::UnitY())) *
                    Quat(Eigen::AngleAxisd(r, Vec3::UnitX()));
  const double rd = tilt_rate.x(), pd = tilt_rate.y(), yd = yaw_rate;
  const Vec3 omega_np_p(rd - yd * std::sin(p), pd * std::cos(r) + yd * std::cos(p) * std::sin(r),
                        -pd * std::sin(r) + yd * std::cos(p) * std::cos(r));
  m.q_nb = (q_np * q_pb_).normalized();
  m.omega_nb_b = q_pb_.conjugate() * omega_np_p;
  return m;
}

}  // namespace rig::kinematics
