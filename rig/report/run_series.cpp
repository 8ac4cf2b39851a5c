#include "rig/report/run_series.h"

#include <algorithm>

#include "rig/io/csv_table.h"
#include "rig/run/run_writer.h"

namespace rig::report {

namespace fs = std::filesystem;

const std::vector<double>& SeriesFile::column(const std::string& name) const {
  const auto it = columns.find(name);
  if (it == columns.end()) throw ResultsError(file + ": no column '" + name + "'");
  return it->second;
}

namespace {

SeriesFile read_series(const fs::path& path) {
  io::CsvOptions opt;
  opt.header = io::HeaderMode::kPresent;
  const auto table = io::read_csv(path, opt);
  if (!table) throw ResultsError(table.error().to_string());
  SeriesFile f;
  f.file = path.filename().string();
  const auto& t = table.value();
  for (std::size_t c = 0; c < t.header().size(); ++c) {
    // The estimators write "nan" for an undefined value; it is kept and not drawn.
    auto col = t.numeric_column(c, io::NonFinite::kAccept);
    if (!col) throw ResultsError(col.error().to_string());
    f.columns[t.header()[c]] = std::move(col.value());
  }
  if (!f.has("t")) throw ResultsError(path.string() + ": no column 't'");
  return f;
}

}  // namespace

RunSeries load_run_series(const RunEntry& run, const std::vector<std::string>& algorithms) {
  const record::FilesRecord files = run.record.files.value_or(record::FilesRecord{});
  // record.json names its series files; a name that leaves the run folder ("../x", "/etc/x") is
  // refused, so that a crafted results folder cannot pull other files into a report.
  const auto in_run = [&](const std::string& name) {
    if (!io::is_safe_path_component(name))
      throw ResultsError((run.dir / "record.json").string() + ": file '" + name +
                         "' is not a file name inside the run folder");
    return run.dir / name;
  };
  RunSeries s;
  // A replay of a recording has no ground truth: its record names no truth file.
  const bool replay = run.record.replay.has_value() && !files.truth;
  if (!replay) s.truth = read_series(in_run(files.truth.value_or("truth.csv")));
  s.imu = read_series(in_run(files.imu.value_or("imu.csv")));
  for (const auto& [alg, name] : files.estimates) {
    if (!algorithms.empty() &&
        std::find(algorithms.begin(), algorithms.end(), alg) == algorithms.end())
      continue;
    s.estimates[alg] = read_series(in_run(name));
  }
  return s;
}

std::vector<double> interpolate(const std::vector<double>& t, const std::vector<double>& y,
                                const std::vector<double>& t_query) {
  std::vector<double> out;
  out.reserve(t_query.size());
  if (t.empty() || y.size() != t.size()) return std::vector<double>(t_query.size(), 0.0);
  std::size_t j = 0;
  for (double q : t_query) {
    if (q <= t.front()) {
      out.push_back(y.front());
      continue;
    }
    if (q >= t.back()) {
      out.push_back(y.back());
      continue;
    }
    while (j + 1 < t.size() && t[j + 1] < q) ++j;
    while (j > 0 && t[j] > q) --j;
    const double a = (q - t[j]) / (t[j + 1] - t[j]);
    out.push_back(y[j] + a * (y[j + 1] - y[j]));
  }
  return out;
}

}  // namespace rig::report
