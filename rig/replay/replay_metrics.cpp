#include "rig/replay/replay_metrics.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "hikz/units.h"

namespace rig::replay {

namespace {

using hikz::Mat3;
using hikz::Quat;
using hikz::Vec3;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using hikz::kDegPerRad;

Mat3 skew(const Vec3& v) {
  Mat3 s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

/// The rotation vector of q (angle in [0, pi]).
Vec3 log_of(Quat q) {
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-15) return 2.0 * q.vec();
  return (2.0 * std::atan2(s, q.w()) / s) * q.vec();
}

Quat exp_of(const Vec3& v) {
  const double a = v.norm();
  if (a < 1e-15) return Quat(1.0, 0.5 * v.x(), 0.5 * v.y(), 0.5 * v.z()).normalized();
  const Vec3 u = v / a;
  return Quat(Eigen::AngleAxisd(a, u));
}

/// J_l^-1(phi): d Log(Exp(u) Exp(phi)) / du at u = 0.
Mat3 inverse_left_jacobian(const Vec3& phi) {
  const double th = phi.norm();
  const Mat3 k = skew(phi);
  if (th < 1e-6) return Mat3::Identity() - 0.5 * k + (1.0 / 12.0) * k * k;
  const double c = 1.0 / (th * th) - (1.0 + std::cos(th)) / (2.0 * th * std::sin(th));
  return Mat3::Identity() - 0.5 * k + c * k * k;
}

/// The chordal mean of unit quaternions: the principal eigenvector of sum q q^T.
Quat chordal_mean(const std::vector<Quat>& qs) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  for (const Quat& q : qs) m += q.coeffs() * q.coeffs().transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(m);
  const Eigen::Vector4d v = es.eigenvectors().col(3);
  Quat q;
  q.coeffs() = v;
  return q.normalized();
}

double cost_of(std::span<const Quat> est, std::span<const Quat> ref, const Quat& l, const Quat& r) {
  double c = 0.0;
  for (std::size_t k = 0; k < est.size(); ++k)
    c += log_of((l * est[k] * r).conjugate() * ref[k]).squaredNorm();
  return c;
}

/// Gauss-Newton with a halving line search from (l, r); returns the cost reached.
double refine(std::span<const Quat> est, std::span<const Quat> ref, Quat& l, Quat& r) {
  double cost = cost_of(est, ref, l, r);
  for (int it = 0; it < 100; ++it) {
    Mat6 h = Mat6::Zero();
    Vec6 g = Vec6::Zero();
    for (std::size_t k = 0; k < est.size(); ++k) {
      const Quat a = (l * est[k] * r).conjugate();
      const Vec3 e = log_of(a * ref[k]);
      Eigen::Matrix<double, 3, 6> j;
      const Mat3 jinv = inverse_left_jacobian(e);
      // L <- Exp(x) L, R <- R Exp(y): e(x, y) = Log(Exp(-y) Exp(-C(a) x) Exp(e))
      j.leftCols<3>() = -jinv * a.toRotationMatrix();
      j.rightCols<3>() = -jinv;
      h += j.transpose() * j;
      g += j.transpose() * e;
    }
    const Vec6 step = h.ldlt().solve(-g);
    if (!step.allFinite()) break;
    double scale = 1.0;
    bool improved = false;
    for (int half = 0; half < 30; ++half, scale *= 0.5) {
      const Quat l2 = (exp_of(scale * step.head<3>()) * l).normalized();
      const Quat r2 = (r * exp_of(scale * step.tail<3>())).normalized();
      const double c2 = cost_of(est, ref, l2, r2);
      if (c2 < cost) {
        l = l2;
        r = r2;
        improved = cost - c2 > 1e-14 * (1.0 + cost);
        cost = c2;
        break;
      }
    }
    if (!improved || scale * step.norm() < 1e-12) break;
  }
  return cost;
}

/// The 24 rotations that map coordinate axes to coordinate axes.
std::vector<Quat> axis_rotations() {
  std::vector<Quat> out;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms) {
    for (int signs = 0; signs < 8; ++signs) {
      Mat3 c = Mat3::Zero();
      for (int i = 0; i < 3; ++i) c(i, p[i]) = (signs >> i & 1) ? -1.0 : 1.0;
      if (c.determinant() > 0.0) out.emplace_back(c);
    }
  }
  return out;
}

/// R from the relative rotations (hand-eye): q_k^-1 q_j = R (r_k^-1 r_j) R^-1, so their rotation
/// vectors relate by C(R); Kabsch on those vectors.
std::optional<Quat> hand_eye(std::span<const Quat> est, std::span<const Quat> ref) {
  const std::size_t gap = std::max<std::size_t>(1, std::min<std::size_t>(50, est.size() / 4));
  Mat3 s = Mat3::Zero();
  for (std::size_t k = 0; k + gap < est.size(); k += std::max<std::size_t>(1, gap / 5)) {
    const Vec3 pe = log_of(est[k].conjugate() * est[k + gap]);
    const Vec3 pr = log_of(ref[k].conjugate() * ref[k + gap]);
    s += pe * pr.transpose();
  }
  if (s.norm() < 1e-12) return std::nullopt;
  Eigen::JacobiSVD<Mat3> svd(s, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 d = Mat3::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return Quat(Mat3(svd.matrixU() * d * svd.matrixV().transpose())).normalized();
}

}  // namespace

double rotation_angle(const Quat& q) { return log_of(q.normalized()).norm(); }

std::optional<TwoRotationFit> fit_two_rotations(std::span<const Quat> est,
                                                std::span<const Quat> ref) {
  if (est.size() != ref.size() || est.size() < 2) return std::nullopt;
  std::vector<Quat> starts = axis_rotations();
  if (const auto h = hand_eye(est, ref)) starts.push_back(*h);
  TwoRotationFit best;
  double best_cost = std::numeric_limits<double>::infinity();
  std::vector<Quat> tmp(est.size());
  for (const Quat& r0 : starts) {
    for (std::size_t k = 0; k < est.size(); ++k) tmp[k] = ref[k] * (est[k] * r0).conjugate();
    Quat l = chordal_mean(tmp);
    Quat r = r0;
    const double c = refine(est, ref, l, r);
    if (c < best_cost) {
      best_cost = c;
      best.left = l;
      best.right = r;
    }
  }
  double sum2 = 0.0, worst = 0.0;
  for (std::size_t k = 0; k < est.size(); ++k) {
    const double a = rotation_angle((best.left * est[k] * best.right).conjugate() * ref[k]);
    sum2 += a * a;
    worst = std::max(worst, a);
  }
  best.samples = est.size();
  best.rms_deg = std::sqrt(sum2 / static_cast<double>(est.size())) * kDegPerRad;
  best.max_deg = worst * kDegPerRad;
  return best;
}

Closure closure_of(std::span<const hikz::Estimate> track) {
  Closure c;
  if (track.empty()) return c;
  for (std::size_t k = 1; k < track.size(); ++k) {
    const Vec3 d = track[k].p_n - track[k - 1].p_n;
    c.path_m += d.norm();
    c.horizontal_path_m += d.head<2>().norm();
  }
  const Vec3 e = track.back().p_n - track.front().p_n;
  c.closure_m = e.norm();
  c.horizontal_closure_m = e.head<2>().norm();
  return c;
}

std::optional<StaticTilt> static_tilt(std::span<const hikz::Estimate> track,
                                      std::span<const hikz::ImuSample> imu) {
  if (track.empty() || imu.empty()) return std::nullopt;
  Vec3 mean = Vec3::Zero();
  for (const auto& s : imu) mean += s.specific_force_b;
  if (mean.norm() <= 0.0) return std::nullopt;
  const Vec3 up_b = mean.normalized();
  StaticTilt t;
  double sum2 = 0.0;
  for (const auto& e : track) {
    // at rest f_b = -C_bn g_n: the estimate's up in the body frame is C_bn (0, 0, -1) (NED)
    const Vec3 up_est = e.q_nb.conjugate() * Vec3(0.0, 0.0, -1.0);
    const double a = std::atan2(up_est.cross(up_b).norm(), up_est.dot(up_b)) * kDegPerRad;
    sum2 += a * a;
    t.max_deg = std::max(t.max_deg, a);
    t.final_deg = a;
  }
  t.rms_deg = std::sqrt(sum2 / static_cast<double>(track.size()));
  return t;
}

}  // namespace rig::replay
