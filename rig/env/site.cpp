#include "rig/env/site.h"

#include <fmt/core.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "hikz/earth.h"
#include "hikz/units.h"

namespace rig::env {

namespace {
using hikz::kRadPerDeg;
}  // namespace

std::span<const hikz::WorldMagneticModel> magnetic_models() {
  static const std::vector<hikz::WorldMagneticModel> models = [] {
    std::vector<hikz::WorldMagneticModel> m;
    for (const char* cof : embedded_wmm_cofs()) m.push_back(hikz::WorldMagneticModel::parse(cof));
    return m;
  }();
  return models;
}

const hikz::WorldMagneticModel* magnetic_model_at(double decimal_year) {
  const hikz::WorldMagneticModel* found = nullptr;
  for (const auto& m : magnetic_models())  // oldest first: a later model wins an overlap
    if (m.date_is_valid(decimal_year)) found = &m;
  return found;
}

std::string magnetic_model_list() {
  std::string out;
  for (const auto& m : magnetic_models())
    out += fmt::format("{}{} {:.1f}-{:.1f}", out.empty() ? "" : ", ", m.model_name(),
                       m.epoch_year(), m.valid_until_year());
  return out;
}

hikz::SiteEarth Environment::earth() const {
  hikz::SiteEarth e;
  e.gravity_mps2 = gravity_mps2;
  e.latitude_rad = site.latitude_deg * kRadPerDeg;
  return e;
}

hikz::NavigationContext Environment::navigation_context() const {
  hikz::NavigationContext c;
  c.latitude_rad = site.latitude_deg * kRadPerDeg;
  c.height_m = site.height_m;
  c.gravity_mps2 = gravity_mps2;
  c.declination_rad = field.declination_rad;
  c.inclination_rad = field.inclination_rad;
  c.field_strength_T = field.total_T;
  return c;
}

Environment make_environment(const Site& site) {
  Environment env;
  env.site = site;
  env.gravity_mps2 = hikz::normal_gravity(site.latitude_deg * kRadPerDeg, site.height_m);
  const hikz::WorldMagneticModel* model = magnetic_model_at(site.decimal_year);
  if (model == nullptr) {  // the nearest model in time; the field's flags say it is outside
    double best = std::numeric_limits<double>::infinity();
    for (const auto& m : magnetic_models()) {
      const double d = std::min(std::abs(site.decimal_year - m.epoch_year()),
                                std::abs(site.decimal_year - m.valid_until_year()));
      if (d < best) best = d, model = &m;
    }
  }
  env.magnetic_model = model->model_name();
  env.field = model->evaluate(
      {site.latitude_deg * kRadPerDeg, site.longitude_deg * kRadPerDeg, site.height_m},
      site.decimal_year);
  return env;
}

}  // namespace rig::env
