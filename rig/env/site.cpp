#include "rig/env/site.h"

#include <numbers>

#include "hikz/earth.h"

namespace rig::env {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
const hikz::WorldMagneticModel& embedded_model() {
  static const hikz::WorldMagneticModel model = hikz::WorldMagneticModel::parse(embedded_wmm_cof());
  return model;
}
}  // namespace

hikz::SiteEarth Environment::earth() const {
  hikz::SiteEarth e;
  e.gravity_mps2 = gravity_mps2;
  e.latitude_rad = site.latitude_deg * kDeg;
  return e;
}

hikz::NavigationContext Environment::navigation_context() const {
  hikz::NavigationContext c;
  c.latitude_rad = site.latitude_deg * kDeg;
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
  env.gravity_mps2 = hikz::normal_gravity(site.latitude_deg * kDeg, site.height_m);
  env.field = embedded_model().evaluate({site.latitude_deg * kDeg, site.longitude_deg * kDeg, site.height_m},
                                        site.decimal_year);
  return env;
}

}  // namespace rig::env
