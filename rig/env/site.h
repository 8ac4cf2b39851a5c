#pragma once
// The site of a run and the environment the IMU sees there: normal gravity for latitude and
// height (WGS-84), Earth rate, and the geomagnetic field from the World Magnetic Model.
#include <span>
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
  /// The model the field came from ("WMM-2020"). When no built-in model is valid at the site's
  /// date, the nearest one, and field.flags carries hikz::kWmmFlagDateOutsideValidity: such a
  /// site is accepted only where no magnetometer is used (scenario::read_site).
  std::string magnetic_model;
  hikz::SiteEarth earth() const;
  hikz::NavigationContext navigation_context() const;
};

/// The WMM coefficient files built into the program (COF text), oldest first.
std::span<const char* const> embedded_wmm_cofs();
/// The built-in World Magnetic Models, oldest first (WMM2015v2, WMM2020, WMM2025).
std::span<const hikz::WorldMagneticModel> magnetic_models();
/// The built-in model valid at `decimal_year` ([epoch, epoch + 5)), or nullptr when none is.
const hikz::WorldMagneticModel* magnetic_model_at(double decimal_year);
/// The built-in models and their validity, for messages: "WMM-2015v2 2015.0-2020.0, ...".
std::string magnetic_model_list();
/// Evaluates gravity and the field at the site with the built-in model valid at its date (the
/// nearest one, flagged, when none is).
Environment make_environment(const Site& site);

}  // namespace rig::env
