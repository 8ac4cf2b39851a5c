// The replay format-file loader (rig/replay/log_format.h) on any text: never throws, never an
// internal error, diagnostics with a message and a place within the text. A loaded format has
// finite unit factors, a rotation for sensor_to_body and an axis permutation per sensor.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "rig/replay/log_format.h"
#include "tests/fuzz/fuzz_check.h"

namespace {
bool signed_permutation(const hikz::Mat3& m) {
  for (int i = 0; i < 3; ++i) {
    int nonzero = 0;
    for (int j = 0; j < 3; ++j) {
      if (m(i, j) != 0.0) {
        ++nonzero;
        if (std::abs(m(i, j)) != 1.0) return false;
      }
    }
    if (nonzero != 1) return false;
  }
  return true;
}
}  // namespace

RIG_FUZZ_TARGET(log_format) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto result = rig::replay::load_log_format_text(text, "fuzz/format.yaml");
  const int lines = static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 1;
  if (!result) {
    RIG_FUZZ_CHECK(!result.errors().empty());
    for (const auto& d : result.errors()) {
      RIG_FUZZ_CHECK(!d.message.empty());
      RIG_FUZZ_CHECK(d.message.rfind("internal error", 0) == std::string::npos);
      RIG_FUZZ_CHECK(d.line >= 0 && d.line <= lines + 1 && d.column >= 0);
    }
    return 0;
  }
  const rig::replay::LogFormat& f = result.value();
  RIG_FUZZ_CHECK(std::isfinite(f.time.scale_to_s) && f.time.scale_to_s > 0.0);
  RIG_FUZZ_CHECK(f.time.column.empty() == (f.time.rate_hz > 0.0));
  RIG_FUZZ_CHECK(std::isfinite(f.gyro.scale_to_si) && std::isfinite(f.accel.scale_to_si));
  RIG_FUZZ_CHECK(signed_permutation(f.gyro.C_sensor_raw) &&
                 signed_permutation(f.accel.C_sensor_raw));
  RIG_FUZZ_CHECK((f.C_bs * f.C_bs.transpose() - hikz::Mat3::Identity()).cwiseAbs().maxCoeff() <
                 1e-9);
  RIG_FUZZ_CHECK(std::abs(f.C_bs.determinant() - 1.0) < 1e-9);
  RIG_FUZZ_CHECK(f.layout.skip_lines >= 0 && f.drop.first >= 0);
  if (f.rest)
    RIG_FUZZ_CHECK(std::isfinite(f.rest->begin_s) && std::isfinite(f.rest->end_s) &&
                   f.rest->begin_s < f.rest->end_s);
  return 0;
}
