// Hostile and malformed input, end to end through the `rig` command: scenarios built to hurt the
// loader (alias bombs, deep nesting, huge numbers, NaN, unknown keys, wrong units, moves beyond
// the table, oversized files, names that leave the results folder), replay logs with missing
// columns, wrong units, time going backwards and oversized cells, and text from files shown in
// reports. Each case must end in a clear error that names its place (file:line:column for YAML,
// file and line for a CSV), before anything runs, and with nothing written. Each records what it
// observed for docs/reliability.md (area "bad input").
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/rig/report_fixture.h"
#include "tests/support/reliability_log.h"

namespace {

namespace fs = std::filesystem;
using rig_test::read_text;
using rig_test::run_rig;
using rig_test::TempDir;
using rig_test::write_text;

/// A valid scenario, short enough to run in a moment, with `extra` lines put at the top level and
/// `move` as its move step's body.
std::string scenario(
    const std::string& top = "name: hostile",
    const std::string& move = "{axis: x, distance_m: 0.05, speed_mps: 0.1, accel_mps2: 0.5}") {
  return "schema_version: 1\n" + top +
         "\n"
         "tables:\n"
         "  linear:\n"
         "    x: {min_m: -0.3, max_m: 0.3, max_speed_mps: 0.2, max_accel_mps2: 1.0}\n"
         "mount: {on: linear}\n"
         "steps:\n"
         "  - rest: {duration_s: 1}\n"
         "  - move: " +
         move +
         "\n"
         "  - rest: {duration_s: 1}\n"
         "algorithms: [strapdown]\n";
}

/// Every file under `dir` (none when it does not exist).
std::vector<fs::path> files_under(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) out.push_back(e.path());
  return out;
}

struct Rejection {
  int exit_code = -1;
  std::string output;
  double seconds = 0.0;
  bool nothing_written = false;
};

/// `rig run FILE --results DIR/results` on a scenario text: the outcome, and whether DIR holds
/// anything but the scenario file afterwards.
Rejection run_scenario(const TempDir& dir, const std::string& file_name, const std::string& text) {
  const fs::path file = dir.path() / file_name;
  write_text(file, text);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r =
      run_rig("run " + file.string() + " --results " + (dir.path() / "results").string());
  Rejection out;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.exit_code = r.exit_code;
  out.output = r.output;
  out.nothing_written =
      files_under(dir.path() / "results").empty() && files_under(dir.path()).size() == 1;
  return out;
}

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

/// Asserts a refused scenario: exit 2, the message at file:line:column, nothing written.
void expect_refused(const std::string& what, const Rejection& r, const std::string& where,
                    const std::string& message) {
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(where + ": error: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
  EXPECT_TRUE(r.nothing_written);
  const bool pass = !::testing::Test::HasFailure();
  const auto at = r.output.find(where);
  rig_test::record_outcome(
      "bad input", what, 1,
      "exit " + std::to_string(r.exit_code) + " in " +
          std::to_string(static_cast<int>(r.seconds * 1000)) + " ms, nothing written; \"" +
          first_line(at == std::string::npos ? r.output : r.output.substr(at)) + "\"",
      pass);
}

TEST(HostileScenario, AnAliasBombIsRefusedAtItsFirstAnchorWithoutExpanding) {
  // GIVEN nine levels of "billion laughs": 10^9 copies of a string once expanded
  // (a stream: GCC 12 warns falsely, -Wrestrict, on the string concatenations)
  std::ostringstream b;
  b << "a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]\n";
  for (int i = 1; i < 10; ++i) {
    b << 'a' << i << ": &a" << i << " [";
    for (int k = 0; k < 10; ++k) b << (k ? ", " : "") << "*a" << i - 1;
    b << "]\n";
  }
  const std::string bomb = b.str();
  TempDir dir("rig-hostile-bomb");
  // WHEN it is run THEN it is refused at the first anchor (line 1, column 5), quickly
  const auto r = run_scenario(dir, "bomb.yaml", bomb + scenario());
  expect_refused("YAML alias bomb (billion laughs, 10^9 expansions)", r,
                 (dir.path() / "bomb.yaml").string() + ":1:5", "anchors");
  EXPECT_LT(r.seconds, 10.0);
}

TEST(HostileScenario, DeepNestingIsRefusedWithItsPlace) {
  TempDir dir("rig-hostile-deep");
  const std::string deep = "x: " + std::string(100000, '[') + std::string(100000, ']') + "\n";
  const auto r = run_scenario(dir, "deep.yaml", deep + scenario());
  expect_refused("nesting 100000 levels deep", r, (dir.path() / "deep.yaml").string() + ":1:19",
                 "nests deeper than 16 levels");
}

TEST(HostileScenario, HugeNanAndInfiniteNumbersAreRefusedAtTheirValue) {
  TempDir dir("rig-hostile-numbers");
  const std::string f = (dir.path() / "n.yaml").string();
  expect_refused("distance_m: 1e400 (beyond double)",
                 run_scenario(dir, "n.yaml", scenario("name: n", "{axis: x, distance_m: 1e400}")),
                 f + ":9:33", "too large");
  expect_refused("distance_m: 1e12 (beyond any table)",
                 run_scenario(dir, "n.yaml", scenario("name: n", "{axis: x, distance_m: 1e12}")),
                 f + ":9:33", "too large");
  expect_refused("speed_mps: .nan",
                 run_scenario(dir, "n.yaml",
                              scenario("name: n", "{axis: x, distance_m: 0.1, speed_mps: .nan}")),
                 f + ":9:49", "must be a finite number");
  expect_refused("accel_mps2: -.inf",
                 run_scenario(dir, "n.yaml",
                              scenario("name: n", "{axis: x, distance_m: 0.1, accel_mps2: -.inf}")),
                 f + ":9:50", "must be a finite number");
  expect_refused("seed: 2^64 (one past uint64)",
                 run_scenario(dir, "n.yaml", scenario("name: n\nseed: 18446744073709551616")),
                 f + ":3:7", "seed must be a whole number");
}

TEST(HostileScenario, UnknownKeysWrongTypesAndWrongUnitsAreRefusedWithAHint) {
  TempDir dir("rig-hostile-keys");
  const std::string f = (dir.path() / "k.yaml").string();
  expect_refused("unknown key (distance_mm for distance_m)",
                 run_scenario(dir, "k.yaml", scenario("name: k", "{axis: x, distance_mm: 50}")),
                 f + ":9:21", "unknown key 'distance_mm' in move step; did you mean 'distance_m'?");
  expect_refused(
      "a unit written in the value (\"0.1 m/s\")",
      run_scenario(dir, "k.yaml",
                   scenario("name: k", "{axis: x, distance_m: 0.1, speed_mps: 0.1 m/s}")),
      f + ":9:49", "speed_mps must be a number, found '0.1 m/s'");
  expect_refused("a number given as a quoted string",
                 run_scenario(dir, "k.yaml", scenario("name: k", "{axis: x, distance_m: \"0.1\"}")),
                 f + ":9:33", "distance_m must be a number");
  expect_refused("a list where a map belongs",
                 run_scenario(dir, "k.yaml", scenario("name: k", "[x, 0.1]")), f + ":9:11",
                 "move must be a map of keys, found a list");
}

TEST(HostileScenario, MovesBeyondTheTableAreRefusedBeforeAnythingMoves) {
  TempDir dir("rig-hostile-limits");
  const std::string f = (dir.path() / "l.yaml").string();
  expect_refused("a move beyond the rail (0.5 m on a 0.3 m rail)",
                 run_scenario(dir, "l.yaml", scenario("name: l", "{axis: x, distance_m: 0.5}")),
                 f + ":9:33", "beyond its travel");
  expect_refused(
      "speed above the table's maximum",
      run_scenario(dir, "l.yaml", scenario("name: l", "{axis: x, distance_m: 0.1, speed_mps: 5}")),
      f + ":9:49", "out of range");
}

TEST(HostileScenario, AnOversizedFileIsRefusedBeforeItIsParsed) {
  TempDir dir("rig-hostile-size");
  const std::string pad = "# " + std::string(2u << 20, 'x') + "\n";
  const auto r = run_scenario(dir, "big.yaml", scenario() + pad);
  expect_refused("a 2 MiB scenario (limit 1 MiB)", r, (dir.path() / "big.yaml").string(),
                 "more than the limit of 1048576 bytes");
}

TEST(HostileScenario, ANameThatWouldLeaveTheResultsFolderIsRefusedAtTheName) {
  TempDir dir("rig-hostile-name");
  const std::string f = (dir.path() / "e.yaml").string();
  for (const std::string name : {"../../escaped", "/tmp/escaped", "a/b", ".."}) {
    expect_refused("scenario name '" + name + "' (leaves the results folder)",
                   run_scenario(dir, "e.yaml", scenario("name: \"" + name + "\"")), f + ":2:7",
                   "cannot name a results folder");
    EXPECT_FALSE(fs::exists(dir.path().parent_path() / "escaped"));
    EXPECT_FALSE(fs::exists("/tmp/escaped"));
  }
  // rig validate says the same without running
  write_text(f, scenario("name: ../../escaped"));
  const auto v = run_rig("validate " + f);
  EXPECT_EQ(v.exit_code, 2) << v.output;
  EXPECT_NE(v.output.find(f + ":2:7: error: name '../../escaped' cannot name a results folder"),
            std::string::npos)
      << v.output;
}

// ------------------------------------------------------------------------------------------------
// replay

/// A format for `t,fx,fy,fz,wx,wy,wz` logs with the given units.
std::string format_with(const char* gyro_unit, const char* accel_unit) {
  std::ostringstream f;
  f << "schema_version: 1\n"
    << "time: {column: t, unit: s}\n"
    << "gyroscope: {columns: [wx, wy, wz], unit: " << gyro_unit << "}\n"
    << "accelerometer: {columns: [fx, fy, fz], unit: " << accel_unit << "}\n";
  return f.str();
}
const std::string kFormat = format_with("rad/s", "m/s^2");

std::string rest_log(int rows, const char* header = "t,fx,fy,fz,wx,wy,wz") {
  std::ostringstream s;
  s << header << '\n';
  for (int i = 0; i < rows; ++i) s << std::to_string(0.01 * i) << ",0,0,-9.81,0,0,0\n";
  return s.str();
}

/// `rig replay` of `log` with `format`; asserts exit 2, the message at its place, no output folder.
void expect_replay_refused(const std::string& what, const std::string& log,
                           const std::string& format, const std::string& where_suffix,
                           const std::string& message, bool where_in_format = false) {
  TempDir dir("rig-hostile-replay");
  write_text(dir.path() / "log.csv", log);
  write_text(dir.path() / "fmt.yaml", format);
  const auto r =
      run_rig("replay --input " + (dir.path() / "log.csv").string() + " --format " +
              (dir.path() / "fmt.yaml").string() + " --out " + (dir.path() / "out").string());
  const std::string where =
      (dir.path() / (where_in_format ? "fmt.yaml" : "log.csv")).string() + where_suffix;
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(where), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
  EXPECT_TRUE(files_under(dir.path() / "out").empty());
  const auto at = r.output.find(where);
  rig_test::record_outcome(
      "bad input", what, 1,
      "exit " + std::to_string(r.exit_code) + ", no output; \"" +
          first_line(at == std::string::npos ? r.output : r.output.substr(at)) + "\"",
      !::testing::Test::HasFailure());
}

TEST(HostileReplay, AMissingColumnIsNamedWithTheHeader) {
  expect_replay_refused("replay log without the column the format names (wz)",
                        rest_log(200, "t,fx,fy,fz,wx,wy,wq"), kFormat, "", "no column named 'wz'");
}

TEST(HostileReplay, AWrongUnitInTheFormatIsRefusedAtItsValue) {
  expect_replay_refused("replay format with a unit it does not know (rpm)", rest_log(200),
                        format_with("rpm", "m/s^2"), ":3:42", "unit 'rpm'", true);
}

TEST(HostileReplay, TimeGoingBackwardsIsRefusedAtItsLine) {
  std::string log = rest_log(200);
  log += "0.5,0,0,-9.81,0,0,0\n";  // line 202: back from 1.99 s to 0.5 s
  expect_replay_refused("replay log whose time goes backwards", log, kFormat,
                        ": line 202, column 1", "is before the previous row's");
}

TEST(HostileReplay, ACellThatOverflowsInItsUnitIsRefused) {
  const std::string fmt = format_with("rad/s", "g");
  std::string log = rest_log(200);
  log += "2.0,0,0,1e308,0,0,0\n";  // finite, but 9.8e308 m/s^2 is not
  expect_replay_refused("replay cell 1e308 g (finite, overflows in m/s^2)", log, fmt, ": line 202",
                        "too large to convert to SI units");
}

TEST(HostileReplay, AnOversizedCellAndAnOversizedFormatAreRefused) {
  std::string log = rest_log(200);
  log += "2.0,0,0," + std::string(1u << 20, '9') + ",0,0,0\n";  // a 1 MB number: not a reading
  expect_replay_refused(
      "replay cell of 1 MB of digits", log, kFormat, ": line 202, column 4",
      "'99999999999999999999999999999999...' (1048576 bytes) in 'fz' is not a number");
  expect_replay_refused("replay format file of 100 KiB (limit 64 KiB)", rest_log(200),
                        kFormat + "# " + std::string(100 * 1024, 'x'), "",
                        "more than the limit of 65536 bytes", true);
}

TEST(HostileReplay, ABinaryFileGivenAsALogIsRefusedWithItsBytesEscaped) {
  // GIVEN a log whose "header" is binary: control bytes, an escape sequence, invalid UTF-8
  std::string log = "\x1b[2J\x01\x02\xff\xfe,\x07\x08\x7f\n";
  for (int i = 0; i < 50; ++i) log += std::string(1, static_cast<char>(i * 5 + 1)) + "\xc3\x28\n";
  TempDir dir("rig-hostile-binary");
  write_text(dir.path() / "log.bin", log);
  write_text(dir.path() / "fmt.yaml", kFormat);
  const auto r =
      run_rig("replay --input " + (dir.path() / "log.bin").string() + " --format " +
              (dir.path() / "fmt.yaml").string() + " --out " + (dir.path() / "out").string());
  // THEN refused (exit 2), and the message quotes the header with every non-printable byte as
  // \xNN: nothing the terminal would execute
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no column named 't'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\\x1b[2J\\x01\\x02\\xff\\xfe"), std::string::npos) << r.output;
  const bool printable = std::all_of(r.output.begin(), r.output.end(), [](char c) {
    const auto b = static_cast<unsigned char>(c);
    return b == '\n' || (b >= 0x20 && b != 0x7f);
  });
  EXPECT_TRUE(printable) << "a control byte reached the terminal";
  EXPECT_TRUE(files_under(dir.path() / "out").empty());
  rig_test::record_outcome("bad input", "a binary file given as a replay log", 1,
                           "exit " + std::to_string(r.exit_code) +
                               ", no output; control bytes quoted as \\xNN: \"" +
                               first_line(r.output).substr(0, 140) + "\"",
                           !::testing::Test::HasFailure());
}

TEST(HostileReplay, ALogWithNoRestIsABadLogThatSaysWhy) {
  // GIVEN a log that moves from its first sample (a turn at a varying rate throughout)
  std::ostringstream log;
  log << "t,fx,fy,fz,wx,wy,wz\n";
  for (int i = 0; i < 1000; ++i) {
    const double t = 0.01 * i;
    log << t << ',' << 2.0 * std::sin(7.0 * t) << ",0,-9.81," << std::cos(3.0 * t) << ','
        << 0.5 * std::sin(11.0 * t) << ",0.3\n";
  }
  TempDir dir("rig-hostile-norest");
  write_text(dir.path() / "log.csv", log.str());
  write_text(dir.path() / "fmt.yaml", kFormat);
  const auto r =
      run_rig("replay --input " + (dir.path() / "log.csv").string() + " --format " +
              (dir.path() / "fmt.yaml").string() + " --out " + (dir.path() / "out").string());
  // THEN a bad log (exit 2) with the reason, naming the file; no JSON library text
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find((dir.path() / "log.csv").string() + ": no rest window found"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("rest_window_s"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("json"), std::string::npos) << r.output;
  // AND the record that says so is kept
  const auto rec = nlohmann::json::parse(std::ifstream(dir.path() / "out" / "record.json"));
  EXPECT_EQ(rec["outcome"], "ERROR");
  EXPECT_EQ(rec["replay"]["rest_window"]["source"], "none");
  rig_test::record_outcome(
      "bad input", "a replay log with no rest window (moving from its first sample)", 1,
      "exit " + std::to_string(r.exit_code) + "; \"" + first_line(r.output).substr(0, 140) + "\"",
      !::testing::Test::HasFailure());
}

// ------------------------------------------------------------------------------------------------
// reports

TEST(HostileReport, TextFromFilesAndDevicesIsEscapedInTheHtmlReport) {
  // GIVEN a real run whose record carries markup in every text a file or device supplies
  TempDir dir("rig-hostile-report");
  write_text(
      dir.path() / "r.yaml",
      scenario("name: report_escape\ndescription: \"<script>alert('description')</script>\""));
  const auto run = run_rig("run " + (dir.path() / "r.yaml").string() + " --results " +
                               (dir.path() / "results").string() + " --json",
                           false);
  ASSERT_LE(run.exit_code, 1) << run.output;
  const auto rec0 = nlohmann::json::parse(run.output);
  const fs::path folder = dir.path() / "results" / rec0["run_id"].get<std::string>();
  auto rec = nlohmann::json::parse(read_text(folder / "record.json"));
  const std::string payload = "<script>alert(1)</script><img src=x onerror=alert(2)>";
  rec["scenario"]["name"] = "s" + payload;
  rec["reason"] = "device said: " + payload;
  rec["rig"]["info"]["sensor_model"] = payload;
  rec["rig"]["info"]["firmware"] = payload;
  rec["site"]["name"] = payload;
  write_text(folder / "record.json", rec.dump(2));
  // WHEN the report is made
  const auto r = run_rig("report " + (dir.path() / "results").string() + " --out " +
                         (dir.path() / "report").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string html = read_text(dir.path() / "report" / "report.html");
  // THEN no markup from the record reaches the page as markup, and the text is shown escaped
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  EXPECT_EQ(html.find("<img src=x"), std::string::npos);
  std::size_t escaped = 0;
  for (auto p = html.find("&lt;script&gt;alert(1)"); p != std::string::npos;
       p = html.find("&lt;script&gt;alert(1)", p + 1))
    ++escaped;
  EXPECT_GE(escaped, 1u);
  // and Markdown viewers, which pass HTML through, get entities in report.md
  const std::string md = read_text(dir.path() / "report" / "report.md");
  EXPECT_EQ(md.find("<script>alert"), std::string::npos);
  EXPECT_EQ(md.find("<img src=x"), std::string::npos);
  EXPECT_NE(md.find("&lt;script&gt;alert(1)"), std::string::npos);
  rig_test::record_outcome(
      "bad input",
      "markup (<script>, <img onerror>) in record.json texts shown in report.html and report.md", 5,
      "no raw markup in report.html or report.md; shown escaped " + std::to_string(escaped) +
          " times in the HTML",
      !::testing::Test::HasFailure());

  // AND a series file named outside the run folder is not opened: the run's figures are left out
  // with a warning (the rest of the report comes from record.json itself)
  const fs::path outside = dir.path() / "outside.csv";
  write_text(outside, "t,x,y,z\n0,1,2,3\n1,4,5,6\n");
  rec["files"]["truth"] = "../../outside.csv";
  write_text(folder / "record.json", rec.dump(2));
  const auto bad = run_rig("report " + (dir.path() / "results").string() + " --out " +
                           (dir.path() / "report2").string());
  EXPECT_EQ(bad.exit_code, 0) << bad.output;
  const auto warn =
      bad.output.find("file '../../outside.csv' is not a file name inside the run folder");
  EXPECT_NE(warn, std::string::npos) << bad.output;
  EXPECT_NE(read_text(dir.path() / "report2" / "report.html")
                .find("is not a file name inside the run folder"),
            std::string::npos);
  rig_test::record_outcome(
      "bad input", "record.json naming a series file outside its run folder (../../outside.csv)", 1,
      "not opened; the run's figures left out with the warning \"" +
          first_line(warn == std::string::npos ? bad.output : bad.output.substr(warn)) + "\"",
      !::testing::Test::HasFailure());
}

}  // namespace
