#include "rig/calibration/calibration_file.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "rig/io/files.h"

namespace rig::calibration {
namespace {

io::CsvError file_error(const std::filesystem::path& file, std::string message,
                        std::size_t line = 0, std::size_t column = 0,
                        io::ErrorKind kind = io::ErrorKind::kInvalidInput) {
  return io::CsvError{kind, file.string(), line, column, std::move(message)};
}

/// Parses an existing calibration file; an absent file is an empty calibration.
io::CsvResult<YAML::Node> read_document(const std::filesystem::path& file, bool must_exist) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    if (must_exist) return file_error(file, "no such file", 0, 0, io::ErrorKind::kSystemFailure);
    YAML::Node doc;
    doc["schema"] = kCalibrationSchema;
    doc["schema_version"] = kCalibrationSchemaVersion;
    return doc;
  }
  std::ifstream in(file);
  if (!in) return file_error(file, "cannot open for reading", 0, 0, io::ErrorKind::kSystemFailure);
  std::stringstream text;
  text << in.rdbuf();
  YAML::Node doc;
  try {
    doc = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    return file_error(file, "not valid YAML: " + e.msg, static_cast<std::size_t>(e.mark.line + 1),
                      static_cast<std::size_t>(e.mark.column + 1));
  }
  if (!doc.IsMap() || !doc["schema"] || !doc["schema"].IsScalar() ||
      doc["schema"].as<std::string>() != kCalibrationSchema)
    return file_error(file, std::string("is not a calibration file (no 'schema: ") +
                                kCalibrationSchema + "'); not touching it");
  const YAML::Node version = doc["schema_version"];
  int v = 0;
  if (!version || !YAML::convert<int>::decode(version, v) || v != kCalibrationSchemaVersion)
    return file_error(file, "schema_version must be " + std::to_string(kCalibrationSchemaVersion),
                      version ? static_cast<std::size_t>(version.Mark().line + 1) : 0,
                      version ? static_cast<std::size_t>(version.Mark().column + 1) : 0);
  return doc;
}

io::CsvResult<hikz::Vec3> read_vector(const std::filesystem::path& file, const YAML::Node& n,
                                      const std::string& key) {
  if (!n.IsMap()) return file_error(file, "a section holding " + key + " is not a map");
  const YAML::Node v = n[key];
  if (!v || !v.IsSequence() || v.size() != 3)
    return file_error(file, key + " must be a list of 3 numbers",
                      v ? static_cast<std::size_t>(v.Mark().line + 1) : 0,
                      v ? static_cast<std::size_t>(v.Mark().column + 1) : 0);
  hikz::Vec3 out;
  for (std::size_t i = 0; i < 3; ++i) {
    double x = 0.0;
    if (!YAML::convert<double>::decode(v[i], x) || !std::isfinite(x))
      return file_error(file, key + "[" + std::to_string(i) + "] is not a finite number",
                        static_cast<std::size_t>(v[i].Mark().line + 1),
                        static_cast<std::size_t>(v[i].Mark().column + 1));
    out(static_cast<Eigen::Index>(i)) = x;
  }
  return out;
}

io::CsvResult<hikz::Mat3> read_matrix(const std::filesystem::path& file, const YAML::Node& n,
                                      const std::string& key) {
  if (!n.IsMap()) return file_error(file, "a section holding " + key + " is not a map");
  const YAML::Node v = n[key];
  if (!v || !v.IsSequence() || v.size() != 3)
    return file_error(file, key + " must be 3 rows of 3 numbers",
                      v ? static_cast<std::size_t>(v.Mark().line + 1) : 0,
                      v ? static_cast<std::size_t>(v.Mark().column + 1) : 0);
  hikz::Mat3 m;
  for (std::size_t r = 0; r < 3; ++r) {
    YAML::Node row;
    row["row"] = v[r];
    auto vec = read_vector(file, row, "row");
    if (!vec) {
      io::CsvError e = vec.error();
      e.message = key + " row " + std::to_string(r + 1) + ": must be 3 numbers";
      return e;
    }
    m.row(static_cast<Eigen::Index>(r)) = vec.value().transpose();
  }
  return m;
}

}  // namespace

YAML::Node yaml_vector(const hikz::Vec3& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (int i = 0; i < 3; ++i) n.push_back(v(i));
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

YAML::Node yaml_matrix(const hikz::Mat3& m) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (int r = 0; r < 3; ++r) n.push_back(yaml_vector(m.row(r).transpose()));
  return n;
}

io::CsvResult<bool> write_calibration_section(const std::filesystem::path& file,
                                              const std::string& section, const YAML::Node& body) {
  auto doc = read_document(file, false);
  if (!doc) return doc.error();
  YAML::Node d = doc.value();
  d[section] = body;
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  out << YAML::Comment("hikz-rig calibration (docs/calibration.md); units in the key names") << d;
  if (!out.good()) return file_error(file, "cannot format the calibration: " + out.GetLastError());
  try {
    io::write_file_atomically(file, std::string(out.c_str()) + "\n");
  } catch (const std::exception& e) {
    return file_error(file, e.what(), 0, 0, io::ErrorKind::kSystemFailure);
  }
  return true;
}

hikz::ImuSample ImuCorrection::apply(const hikz::ImuSample& raw) const {
  hikz::ImuSample c = raw;
  if (accel_bias_mps2) c.specific_force_b -= *accel_bias_mps2;
  if (accel_gain) c.specific_force_b = accel_gain->partialPivLu().solve(c.specific_force_b);
  if (gyro_bias_radps) c.omega_b -= *gyro_bias_radps;
  return c;
}

hikz::MagSample ImuCorrection::apply(const hikz::MagSample& raw) const {
  hikz::MagSample c = raw;
  if (mag) c.m_b = mag->apply(raw.m_b);
  return c;
}

namespace {
io::CsvResult<ImuCorrection> read_imu_correction(const std::filesystem::path& file,
                                                 const YAML::Node& doc);
}  // namespace

io::CsvResult<ImuCorrection> load_imu_correction(const std::filesystem::path& file) {
  auto doc_or = read_document(file, true);
  if (!doc_or) return doc_or.error();
  const YAML::Node doc = doc_or.value();
  for (const char* section : {"six_position", "imu_bias", "mag"}) {
    const YAML::Node n = doc[section];
    if (n && !n.IsMap())
      return file_error(file, std::string(section) + " must be a map of keys",
                        static_cast<std::size_t>(n.Mark().line + 1),
                        static_cast<std::size_t>(n.Mark().column + 1));
  }
  // yaml-cpp throws on a value of the wrong shape deeper down (a subscript of a scalar): an
  // error of the file, never an exception out of the loader.
  try {
    return read_imu_correction(file, doc);
  } catch (const YAML::Exception& e) {
    return file_error(file, "not a valid calibration: " + e.msg,
                      static_cast<std::size_t>(e.mark.line + 1),
                      static_cast<std::size_t>(e.mark.column + 1));
  }
}

namespace {
io::CsvResult<ImuCorrection> read_imu_correction(const std::filesystem::path& file,
                                                 const YAML::Node& doc) {
  ImuCorrection c;
  const auto vec = [&](const YAML::Node& n, const char* key,
                       std::optional<hikz::Vec3>& out) -> std::optional<io::CsvError> {
    auto v = read_vector(file, n, key);
    if (!v) return v.error();
    out = v.value();
    return std::nullopt;
  };
  if (const YAML::Node six = doc["six_position"]) {
    if (auto e = vec(six, "accel_bias_mps2", c.accel_bias_mps2)) return *e;
    if (auto e = vec(six, "gyro_bias_radps", c.gyro_bias_radps)) return *e;
    auto m = read_matrix(file, six, "accel_gain");
    if (!m) return m.error();
    if (std::abs(m.value().determinant()) < 0.5)
      return file_error(file, "six_position.accel_gain is far from a gain matrix (determinant " +
                                  std::to_string(m.value().determinant()) + ")");
    c.accel_gain = m.value();
  }
  if (const YAML::Node bias = doc["imu_bias"]) {
    // The static log's gyro bias is the better one (a long rest); its accel bias assumes the log
    // was level, so the six-position test's wins when both are there.
    if (auto e = vec(bias, "gyro_bias_radps", c.gyro_bias_radps)) return *e;
    if (!c.accel_bias_mps2)
      if (auto e = vec(bias, "accel_bias_mps2", c.accel_bias_mps2)) return *e;
  }
  if (const YAML::Node mag = doc["mag"]) {
    const YAML::Node which = mag["recommended"];
    if (!which || !which.IsScalar() ||
        (which.as<std::string>() != "ellipsoid" && which.as<std::string>() != "min_max"))
      return file_error(file, "mag.recommended must be ellipsoid or min_max",
                        which ? static_cast<std::size_t>(which.Mark().line + 1) : 0,
                        which ? static_cast<std::size_t>(which.Mark().column + 1) : 0);
    const YAML::Node method = mag[which.as<std::string>()];
    if (!method || !method.IsMap())
      return file_error(file,
                        "mag." + which.as<std::string>() + " (the recommended method) is missing");
    std::optional<hikz::Vec3> offset;
    if (auto e = vec(method, "offset_T", offset)) return *e;
    auto k = read_matrix(file, method, "soft_iron");
    if (!k) return k.error();
    hikz::MagnetometerCalibration m;
    m.offset_T = *offset;
    m.soft_iron = k.value();
    c.mag = m;
  }
  return c;
}
}  // namespace

}  // namespace rig::calibration
