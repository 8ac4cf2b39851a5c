// The readers of `rig calibrate` and of a scenario's `calibration:` file on any file content,
// picked by the first byte: the calibration file (rig/calibration/calibration_file.h) and the
// sensor log reader (rig/analysis/sensor_log.h, through the log reader of rig/replay/) with
// our own headers or the description a column mapping with units and sign flips builds. Properties:
// no exception escapes; a loaded correction holds finite values and a gain matrix far from
// singular; a sensor log has at least two samples with strictly increasing times and finite SI
// values; an error names the file and a line that exists in it.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "rig/analysis/sensor_log.h"
#include "rig/calibration/calibration_file.h"
#include "tests/fuzz/fuzz_check.h"
#include "tests/fuzz/fuzz_temp_file.h"

namespace {

std::filesystem::path g_file;
// [content]: kImu, kMag
rig::replay::LogFormat g_mapped[2], g_own[2];

std::size_t text_lines(std::string_view s) {
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')) + 1;
}

void check_error(const rig::io::CsvError& e, std::string_view text) {
  RIG_FUZZ_CHECK(!e.message.empty());
  RIG_FUZZ_CHECK(e.source == g_file.string());
  RIG_FUZZ_CHECK(e.line <= text_lines(text) + 1);
}

}  // namespace

RIG_FUZZ_INIT(calibration) {
  g_file = rig_fuzz::temp_path("calibration");
  rig::analysis::ColumnShorthand mapped;
  mapped.columns = "t=1,fx=-2,fy=3,fz=4,wx=5,wy=-6,wz=7,mx=2,my=3,mz=-4";
  mapped.time_unit = "ms";
  mapped.accel_unit = "g";
  mapped.gyro_unit = "deg/s";
  mapped.mag_unit = "uT";
  mapped.delimiter = ";";
  for (const auto content : {rig::analysis::LogContent::kImu, rig::analysis::LogContent::kMag}) {
    const auto m = rig::analysis::columns_format(mapped, content);
    const auto o = rig::analysis::columns_format({}, content);
    RIG_FUZZ_CHECK(m.ok() && o.ok());
    g_mapped[static_cast<int>(content)] = m.value();
    g_own[static_cast<int>(content)] = o.value();
  }
  return 0;
}

RIG_FUZZ_TARGET(calibration) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  rig_fuzz::write_file(g_file, text);
  const int mode = data[0] % 5;
  if (mode == 0) {
    const auto c = rig::calibration::load_imu_correction(g_file);
    if (!c) {
      check_error(c.error(), text);
      return 0;
    }
    const auto& v = c.value();
    if (v.gyro_bias_radps) RIG_FUZZ_CHECK(v.gyro_bias_radps->allFinite());
    if (v.accel_bias_mps2) RIG_FUZZ_CHECK(v.accel_bias_mps2->allFinite());
    if (v.accel_gain)
      RIG_FUZZ_CHECK(v.accel_gain->allFinite() && std::abs(v.accel_gain->determinant()) >= 0.5);
    if (v.mag) RIG_FUZZ_CHECK(v.mag->offset_T.allFinite() && v.mag->soft_iron.allFinite());
    return 0;
  }
  const auto content =
      mode % 2 == 1 ? rig::analysis::LogContent::kImu : rig::analysis::LogContent::kMag;
  const auto& described = (mode >= 3 ? g_mapped : g_own)[static_cast<int>(content)];
  const auto src = rig::analysis::sensor_source({g_file}, content, described);
  RIG_FUZZ_CHECK(src.ok());
  const auto log = rig::analysis::read_sensor_log(src.value(), content, 50e-6);
  if (!log) {
    check_error(log.error(), text);
    return 0;
  }
  const auto& l = log.value();
  if (content == rig::analysis::LogContent::kImu) {
    RIG_FUZZ_CHECK(l.imu.size() >= 2 && l.mag.empty());
    for (std::size_t i = 0; i < l.imu.size(); ++i) {
      RIG_FUZZ_CHECK(std::isfinite(l.imu[i].t_s) && l.imu[i].specific_force_b.allFinite() &&
                     l.imu[i].omega_b.allFinite());
      if (i > 0) RIG_FUZZ_CHECK(l.imu[i].t_s > l.imu[i - 1].t_s);
    }
  } else {
    RIG_FUZZ_CHECK(l.mag.size() >= 2 && l.imu.empty());
    for (std::size_t i = 0; i < l.mag.size(); ++i) {
      RIG_FUZZ_CHECK(std::isfinite(l.mag[i].t_s) && l.mag[i].m_b.allFinite());
      if (i > 0) RIG_FUZZ_CHECK(l.mag[i].t_s > l.mag[i - 1].t_s);
    }
  }
  return 0;
}
