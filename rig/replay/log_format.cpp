#include "rig/replay/log_format.h"

#include <Eigen/LU>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

#include "hikz/units.h"
#include "rig/scenario/scenario_loader.h"
#include "rig/scenario/yaml_reader.h"

namespace rig::replay {

namespace fs = std::filesystem;
using namespace scenario::yaml;  // NOLINT(google-build-using-namespace)
using scenario::Diagnostic;
using scenario::ErrorKind;

namespace {

constexpr std::size_t kMaxFormatBytes = 64 * 1024;  // a format file is a page of text
constexpr int kMaxDepth = 8;                        // the schema needs 3
using hikz::kRadPerDeg;

/// The format file's choices for a quantity's unit: the unit table's names.
std::vector<std::pair<std::string, double>> unit_choices(Quantity q) {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& u : units_of(q)) out.emplace_back(std::string(u.name), u.to_si);
  return out;
}

FormatResult fail(const std::string& file, ErrorKind kind, std::string message) {
  Diagnostic d;
  d.kind = kind;
  d.file = file;
  d.message = std::move(message);
  return std::vector<Diagnostic>{d};
}

class FormatReader {
 public:
  explicit FormatReader(Diagnostics& d) : r_(d) {}

  void read(const Node& root, LogFormat& f) {
    MapReader top(r_, &root, "the log format",
                  {"schema_version", "name", "description", "delimiter", "skip_lines", "header",
                   "time", "gyroscope", "accelerometer", "magnetometer", "sensor_to_body",
                   "drop_rows", "rest_window_s", "site", "reference"});
    if (!top.valid()) return;
    if (top.integer("schema_version", f.schema_version, closed(1, 1000)) &&
        f.schema_version != kLogFormatSchemaVersion) {
      r_.error(top.mark_of("schema_version"), "schema_version " + std::to_string(f.schema_version) +
                                                  " is not supported by this rig (supported: 1)");
    }
    top.text("name", f.name);
    top.text("description", f.description, false, false);
    read_layout(top, f.layout);
    read_time(top.child("time", Node::Kind::kMap, true), "time", f.time);
    read_sensor(top.child("gyroscope", Node::Kind::kMap, true), "gyroscope", Quantity::kAngularRate,
                f.gyro);
    read_sensor(top.child("accelerometer", Node::Kind::kMap, true), "accelerometer",
                Quantity::kSpecificForce, f.accel);
    read_mag(top.child("magnetometer", Node::Kind::kMap), f);
    if (const Node* n = top.find("sensor_to_body")) read_rotation(*n, f.C_bs);
    read_drop(top.child("drop_rows", Node::Kind::kMap), f.drop);
    if (const Node* n = top.find("rest_window_s")) read_rest(*n, f);
    read_reference(top.child("reference", Node::Kind::kMap), f.reference);
    if (const Node* n = top.child("site", Node::Kind::kMap)) {
      env::Site site;
      // a log without a magnetometer needs no magnetic model: any date reads (gravity only)
      scenario::read_site(r_, n, site,
                          f.mag.source == MagSource::kNone ? scenario::SiteField::kNotNeeded
                                                           : scenario::SiteField::kNeeded);
      f.site = site;
    }
  }

 private:
  void read_layout(MapReader& m, TableLayout& layout) {
    if (const Node* n = m.find("delimiter")) {
      const auto d = n->kind == Node::Kind::kScalar ? delimiter_named(n->value) : std::nullopt;
      if (d) {
        layout.delimiter = *d;
      } else {
        r_.error(n->mark, m.what() + ": delimiter must be " + std::string(kDelimiterNames) +
                              (n->kind == Node::Kind::kScalar ? ", found '" + n->value + "'"
                                                              : std::string()));
      }
    }
    m.integer("skip_lines", layout.skip_lines, closed(0, 100000));
    bool header = true;
    if (m.boolean("header", header))
      layout.header = header ? HeaderLine::kPresent : HeaderLine::kAbsent;
  }

  void read_time(const Node* n, const std::string& what, TimeSpec& t) {
    if (n == nullptr) return;
    MapReader m(r_, n, what, {"column", "unit", "rate_hz"});
    if (!m.valid()) return;
    if (m.has("column") == m.has("rate_hz")) {
      r_.error(m.mark(),
               what + " needs either column (with unit) or rate_hz (rows without time), not " +
                   (m.has("column") ? "both" : "neither"));
      return;
    }
    if (m.has("column")) {
      read_column_name(m.find("column"), what + ".column", t.column);
      m.choice("unit", t.scale_to_s, unit_choices(Quantity::kTime), true);
    } else {
      if (m.has("unit"))
        r_.error(m.mark_of("unit"), what + ": unit applies to a time column; rate_hz is in Hz");
      m.number("rate_hz", t.rate_hz, positive(1e6));
    }
  }

  /// A column: a header name (string) or a 1-based index (whole number).
  void read_column_name(const Node* n, const std::string& what, std::string& out) {
    if (n == nullptr) return;
    if (n->kind != Node::Kind::kScalar || n->value.empty()) {
      r_.error(n->mark,
               what + " must be a column name or a 1-based column number, found " + kind_name(*n));
      return;
    }
    out = n->value;
  }

  void read_columns(const Node* n, const std::string& what, std::array<std::string, 3>& cols) {
    if (n == nullptr) return;
    if (n->kind != Node::Kind::kSequence || n->children.size() != 3) {
      r_.error(n->mark,
               what + " must be a list of 3 columns (x, y, z), each a name or a 1-based number");
      return;
    }
    for (std::size_t i = 0; i < 3; ++i) read_column_name(&n->children[i], what, cols[i]);
  }

  void read_sensor(const Node* n, const std::string& what, Quantity quantity, SensorSpec& s) {
    if (n == nullptr) return;
    MapReader m(r_, n, what, {"columns", "unit", "axes"});
    if (!m.valid()) return;
    if (!m.has("columns")) m.missing("columns");
    read_columns(m.find("columns"), what + ".columns", s.columns);
    m.choice("unit", s.scale_to_si, unit_choices(quantity), true);
    if (const Node* a = m.find("axes")) read_permutation(*a, what + ".axes", s.C_sensor_raw, true);
  }

  void read_mag(const Node* n, LogFormat& f) {
    if (n == nullptr) return;
    MapReader m(r_, n, "magnetometer",
                {"columns", "unit", "axes", "file", "time", "delimiter", "skip_lines", "header",
                 "only_changed_values"});
    if (!m.valid()) return;
    MagSpec& mag = f.mag;
    mag.source = MagSource::kSameFile;
    m.choice<MagSource>("file", mag.source,
                        {{"same", MagSource::kSameFile}, {"second", MagSource::kSecondFile}});
    if (!m.has("columns")) m.missing("columns");
    read_columns(m.find("columns"), "magnetometer.columns", mag.sensor.columns);
    // The field's units, and `normalised`: not a unit but readings scaled to the site's field.
    std::vector<std::pair<std::string, double>> units = unit_choices(Quantity::kMagneticField);
    units.emplace_back("normalised", 0.0);
    if (m.choice("unit", mag.sensor.scale_to_si, units, true) && mag.sensor.scale_to_si == 0.0) {
      mag.normalised = true;
      mag.sensor.scale_to_si = 1.0;  // times the site's field, when the log is read
    }
    if (const Node* a = m.find("axes"))
      read_permutation(*a, "magnetometer.axes", mag.sensor.C_sensor_raw, true);
    m.boolean("only_changed_values", mag.only_changed_values);
    if (mag.source == MagSource::kSecondFile) {
      mag.layout = f.layout;  // unless the second file says otherwise
      read_layout(m, mag.layout);
      if (!m.has("time")) m.missing("time");
      read_time(m.child("time", Node::Kind::kMap), "magnetometer.time", mag.time);
    } else {
      for (const char* k : {"time", "delimiter", "skip_lines", "header"}) {
        if (m.has(k))
          r_.error(m.mark_of(k),
                   std::string("magnetometer: ") + k +
                       " describes a second file; set file: second (and give --input twice)");
      }
    }
  }

  bool read_permutation(const Node& n, const std::string& what, hikz::Mat3& out,
                        bool allow_reflection) {
    std::array<std::string, 3> words;
    bool scalars = n.kind == Node::Kind::kSequence && n.children.size() == 3;
    for (std::size_t i = 0; scalars && i < 3; ++i) {
      scalars = n.children[i].kind == Node::Kind::kScalar;
      if (scalars) words[i] = n.children[i].value;
    }
    if (!scalars) {
      r_.error(n.mark, what + " must be a signed axis permutation such as [+x, -y, -z]");
      return false;
    }
    std::string why;
    const auto c = parse_axis_permutation(words, why);
    if (!c) {
      r_.error(n.mark, what + ": " + why);
      return false;
    }
    if (!allow_reflection && c->determinant() < 0.0) {
      r_.error(
          n.mark,
          what + " [" + join(std::vector<std::string>(words.begin(), words.end())) +
              "] is a reflection (a left-handed frame), not a rotation; flip one more sign, or "
              "correct the sensor's own sign convention with its axes key");
      return false;
    }
    out = *c;
    return true;
  }

  void read_rotation(const Node& n, hikz::Mat3& out) {
    const bool matrix = n.kind == Node::Kind::kSequence && n.children.size() == 3 &&
                        n.children[0].kind == Node::Kind::kSequence;
    if (!matrix) {
      read_permutation(n, "sensor_to_body", out, false);
      return;
    }
    hikz::Mat3 c;
    for (int i = 0; i < 3; ++i) {
      const Node& row = n.children[static_cast<std::size_t>(i)];
      if (row.kind != Node::Kind::kSequence || row.children.size() != 3) {
        r_.error(row.mark, "sensor_to_body: each matrix row must be a list of 3 numbers");
        return;
      }
      for (int j = 0; j < 3; ++j) {
        const Node& e = row.children[static_cast<std::size_t>(j)];
        double x = 0.0;
        if (e.kind != Node::Kind::kScalar || !e.plain ||
            parse_double(e.value, x) != NumberError::kNone) {
          r_.error(e.mark, "sensor_to_body: matrix entries must be finite numbers");
          return;
        }
        c(i, j) = x;
      }
    }
    // Entries typed to 4-6 decimals: orthonormal to 1e-3 is a rotation someone wrote down.
    const double err = (c * c.transpose() - hikz::Mat3::Identity()).cwiseAbs().maxCoeff();
    if (err > 1e-3 || c.determinant() <= 0.0) {
      r_.error(n.mark, "sensor_to_body matrix is not a rotation (C C^T differs from I by " +
                           fmt_num(err) + ", det = " + fmt_num(c.determinant()) +
                           "; needs orthonormal rows and det +1)");
      return;
    }
    out = hikz::Quat(c).normalized().toRotationMatrix();  // the nearest rotation
  }

  void read_drop(const Node* n, DropRows& d) {
    if (n == nullptr) return;
    MapReader m(r_, n, "drop_rows", {"first", "repeated_time", "backwards_time", "non_finite"});
    m.integer("first", d.first, closed(0, 1e8));
    m.boolean("repeated_time", d.repeated_time);
    m.boolean("backwards_time", d.backwards_time);
    m.boolean("non_finite", d.non_finite);
  }

  void read_reference(const Node* n, ReferenceSpec& ref) {
    if (n == nullptr) return;
    MapReader m(r_, n, "reference", {"orientation", "closed_loop", "stationary"});
    if (!m.valid()) return;
    m.boolean("closed_loop", ref.closed_loop);
    m.boolean("stationary", ref.stationary);
    const Node* o = m.child("orientation", Node::Kind::kMap);
    if (o == nullptr) return;
    MapReader om(r_, o, "reference.orientation", {"columns", "order", "rotates"});
    if (!om.valid()) return;
    if (!om.has("columns")) om.missing("columns");
    std::string order = "wxyz";
    om.choice<std::string>("order", order, {{"wxyz", "wxyz"}, {"xyzw", "xyzw"}});
    om.choice<bool>("rotates", ref.orientation_inverse,
                    {{"body_to_reference", false}, {"reference_to_body", true}});
    const Node* c = om.find("columns");
    if (c == nullptr) return;
    if (c->kind != Node::Kind::kSequence || c->children.size() != 4) {
      r_.error(
          c->mark,
          "reference.orientation.columns must be a list of 4 columns (the quaternion's components "
          "in the order given by order:), each a name or a 1-based number");
      return;
    }
    std::array<std::string, 4> cols;
    for (std::size_t i = 0; i < 4; ++i)
      read_column_name(&c->children[i], "reference.orientation.columns", cols[i]);
    if (order == "xyzw") cols = {cols[3], cols[0], cols[1], cols[2]};
    ref.orientation_columns = cols;
  }

  void read_rest(const Node& n, LogFormat& f) {
    double v[2] = {0.0, 0.0};
    bool ok = n.kind == Node::Kind::kSequence && n.children.size() == 2;
    for (std::size_t i = 0; ok && i < 2; ++i) {
      const Node& c = n.children[i];
      ok = c.kind == Node::Kind::kScalar && c.plain &&
           parse_double(c.value, v[i]) == NumberError::kNone;
    }
    if (!ok) {
      r_.error(
          n.mark,
          "rest_window_s must be [begin, end] in s of the log's time (leave it out to detect it)");
      return;
    }
    if (!(v[1] > v[0])) {
      r_.error(n.mark, "rest_window_s [" + fmt_num(v[0]) + ", " + fmt_num(v[1]) +
                           "] is empty: end must be after begin");
      return;
    }
    f.rest = hikz::TimeInterval{v[0], v[1]};
  }

  Reader r_;
};

}  // namespace

const std::vector<UnitName>& units_of(Quantity q) {
  static const std::vector<UnitName> time = {{"s", 1.0}, {"ms", 1e-3}, {"us", 1e-6}, {"ns", 1e-9}};
  static const std::vector<UnitName> rate = {
      {"rad/s", 1.0}, {"radps", 1.0}, {"deg/s", kRadPerDeg}, {"dps", kRadPerDeg}};
  static const std::vector<UnitName> force = {
      {"m/s^2", 1.0}, {"mps2", 1.0}, {"g", kStandardGravity}, {"mg", 1e-3 * kStandardGravity}};
  static const std::vector<UnitName> field = {{"T", 1.0},   {"mT", 1e-3}, {"uT", 1e-6},
                                              {"nT", 1e-9}, {"G", 1e-4},  {"gauss", 1e-4},
                                              {"mG", 1e-7}};
  switch (q) {
    case Quantity::kTime:
      return time;
    case Quantity::kAngularRate:
      return rate;
    case Quantity::kSpecificForce:
      return force;
    case Quantity::kMagneticField:
      return field;
  }
  return time;
}

std::optional<double> unit_to_si(Quantity q, std::string_view name) {
  for (const auto& u : units_of(q))
    if (u.name == name) return u.to_si;
  return std::nullopt;
}

std::string unit_list(Quantity q) {
  std::string out;
  for (const auto& u : units_of(q)) out += (out.empty() ? "" : ", ") + std::string(u.name);
  return out;
}

std::optional<char> delimiter_named(std::string_view name) {
  std::string lower(name);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  static const std::vector<std::pair<std::string_view, char>> words = {
      {"comma", ','}, {"semicolon", ';'}, {"tab", '\t'},
      {"\\t", '\t'},  {"space", ' '},     {"whitespace", ' '}};
  for (const auto& [w, c] : words)
    if (lower == w) return c;
  if (name.size() == 1 && name[0] != '\n' && name[0] != '\r' && name[0] != '#') return name[0];
  return std::nullopt;
}

std::optional<hikz::Mat3> parse_axis_permutation(const std::array<std::string, 3>& words,
                                                 std::string& why) {
  hikz::Mat3 c = hikz::Mat3::Zero();
  bool used[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    std::string_view w = words[static_cast<std::size_t>(i)];
    double sign = 1.0;
    if (!w.empty() && (w.front() == '+' || w.front() == '-')) {
      sign = w.front() == '-' ? -1.0 : 1.0;
      w.remove_prefix(1);
    }
    if (w.size() != 1 || (w[0] != 'x' && w[0] != 'y' && w[0] != 'z')) {
      why = "'" + words[static_cast<std::size_t>(i)] +
            "' is not an axis (allowed: +x, -x, +y, -y, +z, -z)";
      return std::nullopt;
    }
    const int axis = w[0] - 'x';
    if (used[axis]) {
      why = std::string("axis ") + w[0] + " is used twice (each of x, y, z exactly once)";
      return std::nullopt;
    }
    used[axis] = true;
    c(i, axis) = sign;
  }
  return c;
}

FormatResult load_log_format_text(std::string_view text, const std::string& file_name) {
  try {
    if (text.size() > kMaxFormatBytes)
      return fail(file_name, ErrorKind::kNotSupported,
                  "the document is " + std::to_string(text.size()) +
                      " bytes, more than the limit of " + std::to_string(kMaxFormatBytes) +
                      " bytes for a log format");
    Diagnostics diag(file_name, 100);
    const std::optional<Node> root =
        parse_tree(text, diag, kMaxDepth, "the log format needs at most 3");
    if (!root || root->kind == Node::Kind::kNull) {
      if (diag.empty())
        diag.add(
            YAML::Mark::null_mark(),
            "the file is empty; a log format needs at least time:, gyroscope: and accelerometer:");
      return diag.take();
    }
    if (!diag.empty()) return diag.take();
    LogFormat f;
    f.file = file_name;
    f.name = fs::path(file_name).stem().string();
    FormatReader(diag).read(*root, f);
    if (!diag.empty()) return diag.take_sorted();
    return f;
  } catch (const std::exception& e) {
    return fail(file_name, ErrorKind::kSystemFailure,
                std::string("internal error while loading: ") + e.what());
  }
}

FormatResult load_log_format_file(const fs::path& file) {
  const std::string name = file.string();
  try {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
      return fail(name, ErrorKind::kSystemFailure,
                  fs::exists(file, ec) ? "not a regular file" : "no such file");
    const auto size = fs::file_size(file, ec);
    if (!ec && size > kMaxFormatBytes)
      return fail(name, ErrorKind::kNotSupported,
                  "the file is " + std::to_string(size) + " bytes, more than the limit of " +
                      std::to_string(kMaxFormatBytes) + " bytes for a log format");
    std::ifstream in(file, std::ios::binary);
    if (!in) return fail(name, ErrorKind::kSystemFailure, "cannot open the file for reading");
    std::string text(kMaxFormatBytes + 1, '\0');
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    text.resize(static_cast<std::size_t>(in.gcount()));
    return load_log_format_text(text, name);
  } catch (const std::exception& e) {
    return fail(name, ErrorKind::kSystemFailure, std::string("cannot read the file: ") + e.what());
  }
}

LogFormat rig_run_format() {
  LogFormat f;
  f.name = "rig-run";
  f.description = "a rig run folder: imu.csv and mag.csv in SI units, body frame";
  f.layout.header = HeaderLine::kPresent;
  f.time.column = "t";
  f.gyro.columns = {"wx", "wy", "wz"};
  f.accel.columns = {"fx", "fy", "fz"};
  f.mag.source = MagSource::kSecondFile;
  f.mag.sensor.columns = {"mx", "my", "mz"};
  f.mag.layout = f.layout;
  f.mag.time.column = "t";
  return f;
}

LogFormat rig_mag_csv_format() {
  LogFormat f;
  f.name = "rig-mag-csv";
  f.description = "a rig run's mag.csv on its own: tesla, body frame";
  f.layout.header = HeaderLine::kPresent;
  f.time.column = "t";
  f.gyro.columns = {"", "", ""};
  f.accel.columns = {"", "", ""};
  f.mag.source = MagSource::kSameFile;
  f.mag.sensor.columns = {"mx", "my", "mz"};
  return f;
}

}  // namespace rig::replay
