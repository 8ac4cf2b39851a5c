#pragma once
// The site of a run and the environment the IMU sees there: normal gravity for latitude and
// height (WGS-84), Earth rate, and the geomagnetic field from the World Magnetic Model.
#include <string>

#include "hikz/estimator.h"
#include "hikz/motion.h"
#include "hikz/wmm.h"

namespace rig::env {

struct Site {
  std::string name = "Mexicali";
  double latitude_deg = 32.62;
  double longitude_deg = -115.45;
  double height_m = 0.0;
  double decimal_year = 2026.5;
};

struct Environment {
  Site site;
  double gravity_mps2 = 9.80665;
  hikz::GeomagneticField field;
  hikz::SiteEarth earth() const;
  hikz::NavigationContext navigation_context() const;
};

/// The WMM2025 coefficients built into the program.
const char* embedded_wmm_cof();
/// Evaluates gravity and the field at the site with the embedded model.
Environment make_environment(const Site& site);

}  // namespace rig::env
