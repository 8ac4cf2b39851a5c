#include "rig/commands/demo.h"

#include <fmt/core.h>

#include <nlohmann/json.hpp>
#include <numbers>

#include "hikz/pipelines.h"
#include "hikz/units.h"
#include "rig/env/site.h"
#include "rig/scoring/metrics.h"
#include "rig/sim/simulated_imu.h"

namespace rig::commands {

namespace {
using hikz::kRadPerDeg;

struct BuiltinScenario {
  const char* name;
  const char* description;
  kinematics::Trajectory trajectory;
};

// Thesis chapter 4 motions: a 0.2 m move on the linear table, a 90 deg turn of the rotary
// plate, and both at once (experiment 7), each between rests.
std::vector<BuiltinScenario> builtin_scenarios() {
  using kinematics::ProfileShape;
  std::vector<BuiltinScenario> out;
  {
    kinematics::Trajectory t;
    t.rest(3.0).move(hikz::Vec3::UnitX(), 0.2, 0.1, 0.2, ProfileShape::kSCurve).rest(3.0);
    out.push_back({"x_plus", "linear table: +0.2 m along x", std::move(t)});
  }
  {
    kinematics::Trajectory t;
    t.rest(3.0)
        .turn(90.0 * kRadPerDeg, 45.0 * kRadPerDeg, 90.0 * kRadPerDeg, ProfileShape::kSCurve)
        .rest(3.0);
    out.push_back({"yaw_plus", "rotary plate: +90 deg yaw", std::move(t)});
  }
  {
    kinematics::Trajectory t;
    t.rest(3.0)
        .move_turn(hikz::Vec3::UnitX(), 0.2, 0.1, 0.2, 90.0 * kRadPerDeg, 45.0 * kRadPerDeg,
                   90.0 * kRadPerDeg, ProfileShape::kSCurve)
        .rest(3.0);
    out.push_back({"move_turn", "experiment 7: +0.2 m and +90 deg at once", std::move(t)});
  }
  return out;
}

int run_demo(std::uint64_t seed, bool json) {
  const env::Environment environment = env::make_environment(env::Site{});
  sim::ImuErrorSettings errors;
  errors.seed = seed;
  nlohmann::json out = nlohmann::json::array();
  if (!json) {
    fmt::print(
        "Simulated rig at {} ({:.2f}, {:.2f}), g = {:.5f} m/s^2, declination {:.2f} deg, seed {}\n",
        environment.site.name, environment.site.latitude_deg, environment.site.longitude_deg,
        environment.gravity_mps2, environment.field.declination_rad / kRadPerDeg, seed);
  }
  for (auto& sc : builtin_scenarios()) {
    const Recording rec = sim::record_trajectory(sc.trajectory, environment, errors);
    if (!json) {
      fmt::print("\n{} ({})\n  {:<10} {:>14} {:>12} {:>15}\n", sc.name, sc.description, "pipeline",
                 "final err [m]", "rmse [m]", "yaw err [deg]");
    }
    for (const auto& name : hikz::pipeline_names()) {
      auto est = hikz::make_estimator(name);
      const auto track =
          hikz::run_offline(*est, environment.navigation_context(), rec.imu, rec.mag, rec.rest);
      const auto metrics =
          scoring::trajectory_metrics(scoring::align_initial_heading(track, rec.truth), rec.truth);
      nlohmann::json m;
      for (const auto& x : metrics) m[x.name] = x.value;
      out.push_back({{"scenario", sc.name}, {"pipeline", name}, {"metrics", m}});
      if (!json) {
        fmt::print("  {:<10} {:>14.4f} {:>12.4f} {:>15.2f}\n", name,
                   m["final_position_error"].get<double>(), m["position_rmse"].get<double>(),
                   m["final_yaw_error"].get<double>() / kRadPerDeg);
      }
    }
  }
  if (json) fmt::print("{}\n", out.dump(2));
  return 0;
}
}  // namespace

void add_demo_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("demo", "run every pipeline on the built-in scenarios (simulated rig)");
  auto seed = std::make_shared<std::uint64_t>(1);
  auto json = std::make_shared<bool>(false);
  cmd->add_option("--seed", *seed, "seed of the sensor error model");
  cmd->add_flag("--json", *json, "print the results as JSON");
  cmd->callback([seed, json] {
    const int rc = run_demo(*seed, *json);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace rig::commands
