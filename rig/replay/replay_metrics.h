#pragma once
// Frame-free scores of a replayed track against what the log holds (docs/replay.md, "Scoring a
// replay"): the orientation against a reference quaternion after fitting the two fixed rotations
// that relate the frames, the closure of a closed loop, and the tilt of a log at rest.
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "hikz/types.h"

namespace rig::replay {

/// q_ref(t) = L * q_est(t) * R: L takes the estimator's navigation frame to the reference's
/// world frame, R the reference body's axes to the estimator's body axes. Neither is known for a
/// recorded log (the reference's world axes and its marker frame are arbitrary), so both are
/// fitted; what is left is the estimate's orientation error, independent of those frames.
struct TwoRotationFit {
  hikz::Quat left = hikz::Quat::Identity();   ///< L, estimator navigation frame -> reference frame
  hikz::Quat right = hikz::Quat::Identity();  ///< R, reference body -> estimator body
  double rms_deg = 0.0;  ///< RMS over the samples of the angle of (L q_est R)^-1 q_ref
  double max_deg = 0.0;
  std::size_t samples = 0;
};

/// Minimises the sum of squared residual angles over L and R (Gauss-Newton on SO(3) x SO(3)
/// with the exact Jacobian of the rotation log), started from every one of the 24 rotations that
/// map axes to axes for R (with L the chordal mean given R) and from a hand-eye estimate of R
/// from the relative rotations: the cost has local minima (a single alternation of chordal means
/// stops in one; docs/real-data.md), and the best of the starts is kept. `est` and `ref` are
/// paired samples (same length, same instants). std::nullopt for fewer than 2 pairs.
std::optional<TwoRotationFit> fit_two_rotations(std::span<const hikz::Quat> est,
                                                std::span<const hikz::Quat> ref);

/// The angle of a rotation, rad, in [0, pi].
double rotation_angle(const hikz::Quat& q);

/// Closure of a track that should end where it started.
struct Closure {
  double path_m = 0.0;             ///< length of the estimated path, 3-D
  double closure_m = 0.0;          ///< |p(end) - p(start)|, 3-D
  double horizontal_path_m = 0.0;  ///< the same in the horizontal plane (N, E)
  double horizontal_closure_m = 0.0;
  double fraction() const { return path_m > 0.0 ? closure_m / path_m : 0.0; }
  double horizontal_fraction() const {
    return horizontal_path_m > 0.0 ? horizontal_closure_m / horizontal_path_m : 0.0;
  }
};
Closure closure_of(std::span<const hikz::Estimate> track);

/// The tilt of each estimate against the log's mean specific force (the direction of up for a
/// sensor that never moves): the angle between C_bn * (0, 0, -1) and the mean f_b.
struct StaticTilt {
  double rms_deg = 0.0;
  double max_deg = 0.0;
  double final_deg = 0.0;
};
std::optional<StaticTilt> static_tilt(std::span<const hikz::Estimate> track,
                                      std::span<const hikz::ImuSample> imu);

}  // namespace rig::replay
