#include "rig/sim/sim_rig.h"

#include <type_traits>
#include <variant>

#include "hikz/rotation.h"
#include "rig/io/ground_motion.h"
#include "rig/run/playback_command.h"
#include "rig/sim/sim_faults.h"
#include "rig/sim/simulated_imu.h"
#include "rig/tables/shaking_table.h"

namespace rig::sim {

namespace {
Vec3 axis_vector(scenario::LinearAxis a) {
  switch (a) {
    case scenario::LinearAxis::kX:
      return Vec3::UnitX();
    case scenario::LinearAxis::kY:
      return Vec3::UnitY();
    case scenario::LinearAxis::kZ:
      return Vec3::UnitZ();
  }
  return Vec3::UnitX();
}

void record_shake(StepRecord& rec, const tables::ShakeResult& r) {
  // The IMU rides on the structure's top floor: its stroke is the ground truth of the
  // displacement metrics; the platform's and the lost steps say what the table executed.
  rec.executed["stroke_m"] = r.structure_stroke_m;
  rec.executed["platform_stroke_m"] = r.platform_stroke_m;
  rec.executed["lost_steps"] = static_cast<double>(r.stepper.lost_full_steps);
  rec.executed["final_offset_m"] = r.final_offset_m;
}
}  // namespace

kinematics::Trajectory trajectory_from_scenario(const scenario::Scenario& sc,
                                                std::vector<StepRecord>* steps) {
  const double heading = sc.mount.table_heading_rad;
  kinematics::Trajectory t(hikz::quat_from_euler(sc.mount.rpy_rad), heading);
  // The table axes are rotated by the table's heading in n.
  const hikz::Quat q_heading(Eigen::AngleAxisd(heading, Vec3::UnitZ()));
  // The shaking table's structure keeps vibrating (its first mode rings down over seconds,
  // zeta = 0.02) after the command ends. A sampled segment that stopped at the command's end
  // would hand the next step a top floor still moving at tens of mm/s, and the truth would then
  // jump to zero velocity with no acceleration in the IMU data to show it (an inertial filter
  // integrating that data correctly ends with the velocity the truth dropped). So when a rest
  // follows a shaker step, the table's physics runs through that rest too: the stepper holds
  // still, the structure rings down, and the rest's record covers that free vibration.
  // Returns the rest's duration when the step at index i + 1 is a rest, else 0.
  auto following_rest_s = [&](std::size_t i) {
    if (i + 1 >= sc.steps.size()) return 0.0;
    const auto* r = std::get_if<scenario::RestStep>(&sc.steps[i + 1].action);
    return r ? r->duration_s : 0.0;
  };
  auto shaker_with_ring_down = [&](double ring_s) {
    tables::ShakerSimOptions o;
    o.settle_s = ring_s;
    return tables::ShakingTable(sc.tables.shaker, o);
  };
  for (std::size_t i = 0; i < sc.steps.size(); ++i) {
    const auto& step = sc.steps[i];
    StepRecord rec;
    double ring_s = 0.0;  // > 0: this step's sampled segment also covers the following rest
    rec.label = step.label;
    rec.start_s = t.duration();
    std::visit(
        [&](const auto& a) {
          using T = std::decay_t<decltype(a)>;
          if constexpr (std::is_same_v<T, scenario::RestStep>) {
            rec.kind = "rest";
            t.rest(a.duration_s, step.label);
          } else if constexpr (std::is_same_v<T, scenario::MoveStep>) {
            rec.kind = "move";
            rec.commanded["distance_m"] = a.distance_m;
            t.move(q_heading * axis_vector(a.axis), a.distance_m, a.speed_mps, a.accel_mps2,
                   a.profile, step.label);
          } else if constexpr (std::is_same_v<T, scenario::TurnStep>) {
            rec.kind = "turn";
            rec.commanded["angle_rad"] = a.angle_rad;
            t.turn(a.angle_rad, a.rate_radps, a.accel_radps2, a.profile, step.label);
          } else if constexpr (std::is_same_v<T, scenario::MoveTurnStep>) {
            rec.kind = "move_turn";
            rec.commanded["distance_m"] = a.move.distance_m;
            rec.commanded["angle_rad"] = a.turn.angle_rad;
            t.move_turn(q_heading * axis_vector(a.move.axis), a.move.distance_m, a.move.speed_mps,
                        a.move.accel_mps2, a.turn.angle_rad, a.turn.rate_radps, a.turn.accel_radps2,
                        a.move.profile, step.label);
          } else if constexpr (std::is_same_v<T, scenario::SineStep>) {
            rec.kind = "sine";
            rec.commanded["frequency_hz"] = a.frequency_hz;
            rec.commanded["stroke_m"] = a.stroke_m;
            if (sc.tables.shaker.present) {
              // The shaking table's physics: stepper, platform, structure; the IMU on top.
              ring_s = following_rest_s(i);
              const tables::ShakeResult r = shaker_with_ring_down(ring_s).run(a);
              record_shake(rec, r);
              t.sampled(r.imu, step.label);
              if (ring_s > 0.0) rec.end_s = rec.start_s + tables::SineCommand(a).duration_s;
            } else {
              rec.executed["stroke_m"] = a.stroke_m;  // an ideal table: the command is the motion
              t.sine(q_heading * Vec3::UnitX(), a.frequency_hz, a.stroke_m / 2.0, a.cycles,
                     a.ramp_s, step.label);
            }
          } else if constexpr (std::is_same_v<T, scenario::TiltStep>) {
            rec.kind = "tilt";
            rec.commanded["roll_rad"] = a.roll_rad;
            rec.commanded["pitch_rad"] = a.pitch_rad;
            t.tilt(a.roll_rad, a.pitch_rad, a.rate_radps, a.accel_radps2,
                   kinematics::ProfileShape::kSCurve, step.label);
          } else if constexpr (std::is_same_v<T, scenario::PlaybackStep>) {
            rec.kind = "playback";
            if (!sc.tables.shaker.present)
              throw RigError("playback needs the shaking table (step '" + step.label + "')");
            const io::TableCommand command = rig::run::playback_command(a);
            rec.commanded["stroke_m"] = command.peak_to_peak_m;
            ring_s = following_rest_s(i);
            const tables::ShakeResult r = shaker_with_ring_down(ring_s).run(command);
            record_shake(rec, r);
            t.sampled(r.imu, step.label);
            if (ring_s > 0.0) rec.end_s = rec.start_s + command.duration_s();
          }
        },
        step.action);
    if (ring_s > 0.0) {
      // The following rest was simulated with this step: record it, ring-down and all.
      StepRecord rest;
      rest.kind = "rest";
      rest.label = sc.steps[i + 1].label;
      rest.start_s = rec.end_s;
      rest.end_s = t.duration();
      if (steps) {
        steps->push_back(rec);
        steps->push_back(rest);
      }
      ++i;
      continue;
    }
    rec.end_s = t.duration();
    if (steps) steps->push_back(rec);
  }
  return t;
}

RunRecording SimRig::execute(const scenario::Scenario& sc, std::uint64_t seed) {
  // The scenario's faults for this repetition (seed = scenario seed + repetition), then the
  // rig's own; refused before anything is simulated when the sim rig cannot model one.
  std::vector<scenario::FaultSpec> faults;
  const auto repetition = static_cast<int>(seed - sc.seed);
  for (const auto& f : sc.faults)
    if (!f.repetition || *f.repetition == repetition) faults.push_back(f);
  faults.insert(faults.end(), faults_.begin(), faults_.end());
  for (const auto& f : faults)
    if (const std::string why = sim_fault_refusal(f); !why.empty()) throw RigError(why);
  RunRecording out;
  out.rig_kind = kind();
  const kinematics::Trajectory traj = trajectory_from_scenario(sc, &out.steps);
  const env::Environment environment = env::make_environment(sc.site);
  ImuErrorSettings errors = sc.imu.errors;
  errors.seed = seed;
  SamplingSettings sampling;
  sampling.imu_rate_hz = sc.imu.rate_hz;
  sampling.mag_rate_hz = sc.imu.mag_rate_hz;
  out.data = record_trajectory(traj, environment, errors, sampling);
  out.rig_info["sensor_model"] = "rig::sim::ImuErrorModel";
  apply_sim_faults(faults, traj, out);
  return out;
}

}  // namespace rig::sim
