// The report in a real browser: headless Chromium loads report.html from disk, takes a
// screenshot and dumps the DOM it built; the page must have its sections and figures and must
// not have logged anything to the console.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>

#include "tests/rig/report_fixture.h"

namespace {

namespace fs = std::filesystem;
using rig_test::read_text;

const char* kChromium = "/usr/bin/chromium";

std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

std::uint32_t be32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(s[at + i]);
  return v;
}

/// Where the screenshots are kept after the test: $RIG_TEST_ARTIFACTS, else test-artifacts/
/// in the build folder (beside rig/rig).
fs::path artifact_dir() {
  const char* env = std::getenv("RIG_TEST_ARTIFACTS");
  const fs::path dir = env && *env
                           ? fs::path(env)
                           : fs::path(RIG_BINARY).parent_path().parent_path() / "test-artifacts";
  fs::create_directories(dir);
  return dir;
}

std::string chromium(const fs::path& profile, const std::string& args) {
  return "timeout 120 " + std::string(kChromium) +
         " --headless=new --disable-gpu --no-sandbox --no-first-run --user-data-dir=" +
         profile.string() + " --enable-logging=stderr --v=0 " + args;
}

/// What a page measures of report.html loaded into a 1300 x 1000 frame: the time from the
/// page's start to the frame's load event and to its first layout, where the headline table's
/// top is, and the most points any polyline (and any one figure) has.
struct PageMeasure {
  double load_ms = -1, layout_ms = -1, headline_top = -1;
  long max_points = -1, max_figure_points = -1, polylines = -1;
  std::string raw;
};

PageMeasure measure_in_chromium(const fs::path& html, const fs::path& work) {
  // The measuring page sits in `work`, outside the report's folder, and frames the report by its
  // file URL (--allow-file-access-from-files lets it read the frame's document).
  fs::create_directories(work);
  const fs::path page = work / "measure.html";
  rig_test::write_text(
      page, R"(<!DOCTYPE html><html><head><meta charset="utf-8"></head><body style="margin:0">
<iframe id="f" src="file://)" +
                fs::absolute(html).string() +
                R"(" style="width:1300px;height:1000px;border:0"></iframe>
<pre id="out">pending</pre>
<script>
document.getElementById('f').addEventListener('load', () => {
  const load = performance.now();
  let info = 'load-ms ' + load.toFixed(1);
  try {
    const d = document.getElementById('f').contentDocument;
    const h = d.getElementById('table-headline');
    info += ' headline-top ' + (h ? h.getBoundingClientRect().top.toFixed(1) : -1);
    info += ' layout-ms ' + performance.now().toFixed(1);
    let maxp = 0, maxf = 0, n = 0;
    for (const svg of d.querySelectorAll('svg')) {
      let f = 0;
      for (const p of svg.querySelectorAll('polyline')) {
        const k = p.points.numberOfItems;
        maxp = Math.max(maxp, k), f += k, ++n;
      }
      maxf = Math.max(maxf, f);
    }
    info += ' max-points ' + maxp + ' max-figure-points ' + maxf + ' polylines ' + n;
  } catch (e) { info += ' error ' + e; }
  document.getElementById('out').textContent = 'MEASURE ' + info + ' END';
});
</script></body></html>
)");
  const fs::path dom = work / "measure-dom.html", log = work / "measure.log";
  const std::string cmd =
      chromium(work / "profile",
               "--allow-file-access-from-files --window-size=1300,1000 --dump-dom file://" +
                   page.string()) +
      " > " + dom.string() + " 2> " + log.string();
  PageMeasure m;
  if (std::system(cmd.c_str()) != 0) return m;
  const std::string d = read_text(dom);
  const auto a = d.find("MEASURE "), b = d.find(" END", a);
  if (a == std::string::npos || b == std::string::npos) return m;
  m.raw = d.substr(a + 8, b - a - 8);
  std::istringstream in(m.raw);
  for (std::string key; in >> key;) {
    if (key == "load-ms")
      in >> m.load_ms;
    else if (key == "layout-ms")
      in >> m.layout_ms;
    else if (key == "headline-top")
      in >> m.headline_top;
    else if (key == "max-points")
      in >> m.max_points;
    else if (key == "max-figure-points")
      in >> m.max_figure_points;
    else if (key == "polylines")
      in >> m.polylines;
  }
  return m;
}

/// A page must be laid out this soon after it starts loading (ms).
constexpr double kMaxLayoutMs = 2000;

/// The most points a drawn series may have (LinePlot::max_points_per_series, 800, plus the last
/// sample) and a figure (eight series).
constexpr long kMaxPointsPerLine = 801, kMaxPointsPerFigure = 8 * 801;

/// What every measured report must show: the headline table's top above the fold at 1300 x 1000,
/// no line or figure drawn through more points than its bound, the page laid out in under 2 s.
void expect_first_screen_and_budget(const PageMeasure& m) {
  EXPECT_GE(m.headline_top, 0) << m.raw;
  EXPECT_LT(m.headline_top, 1000) << m.raw;
  EXPECT_LE(m.max_points, kMaxPointsPerLine) << m.raw;
  EXPECT_LE(m.max_figure_points, kMaxPointsPerFigure) << m.raw;
  EXPECT_LT(m.layout_ms, kMaxLayoutMs) << m.raw;
}

TEST(ReportInChromium, LoadsWithItsSectionsAndFiguresAndLogsNoError) {
  if (!fs::exists(kChromium)) {
    GTEST_SKIP() << kChromium << " is not installed (Debian package `chromium`, which "
                 << ".ci/install-deps installs); the report was not tested in a browser";
  }
  // GIVEN a report of two exp1 runs and a shaking-table run
  const auto& runs = rig_test::shared_runs();
  rig_test::TempDir out("rig-report-browser");
  const auto made =
      rig_test::run_rig("report " + runs.results.string() + " --out " + out.path().string());
  ASSERT_EQ(made.exit_code, 0) << made.output;
  const fs::path html = out.path() / "report.html";
  const std::string page = read_text(html);

  // WHEN Chromium opens it, screenshots it and dumps its DOM
  const fs::path png = out.path() / "screenshot.png";
  const fs::path dom = out.path() / "dom.html";
  const fs::path log = out.path() / "chromium.log";
  const fs::path profile = out.path() / "profile";
  const std::string cmd = "timeout 120 " + std::string(kChromium) +
                          " --headless=new --disable-gpu --no-sandbox --no-first-run"
                          " --user-data-dir=" +
                          profile.string() +
                          " --enable-logging=stderr --v=0 --window-size=1280,2000"
                          " --screenshot=" +
                          png.string() + " --dump-dom file://" + html.string() + " > " +
                          dom.string() + " 2> " + log.string();
  const int status = std::system(cmd.c_str());
  const std::string stderr_text = read_text(log);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd << "\n" << stderr_text;

  // THEN the screenshot is a 1280 x 2000 PNG with more than a blank page in it
  const std::string shot = read_text(png);
  ASSERT_GT(shot.size(), 24u) << stderr_text;
  EXPECT_EQ(shot.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(be32(shot, 16), 1280u);
  EXPECT_EQ(be32(shot, 20), 2000u);
  // A blank page compresses to a few kilobytes; text, tables and plot lines do not.
  EXPECT_GT(shot.size(), 40000u);

  // and the DOM the browser built has the contents, every section and every figure
  const std::string d = read_text(dom);
  EXPECT_NE(d.find("<nav id=\"toc\">"), std::string::npos);
  for (const char* id : {"headline", "overview", "references", "distributions", "runs"})
    EXPECT_NE(d.find(std::string("<h2 id=\"") + id + "\""), std::string::npos) << id;
  const std::size_t svgs = count(page, "<svg ");
  EXPECT_GE(svgs, 22u);  // 9 + 11 run figures, >= 2 distributions
  EXPECT_EQ(count(d, "<svg "), svgs);
  EXPECT_EQ(count(d, "<polyline"), count(page, "<polyline"));
  EXPECT_EQ(count(d, "<table>"), count(page, "<table>"));
  EXPECT_GT(count(d, "<td"), 500u);

  // and the page logged nothing: Chromium writes console messages and uncaught exceptions
  // from the page as ":CONSOLE" lines on stderr.
  std::istringstream lines(stderr_text);
  for (std::string line; std::getline(lines, line);) {
    EXPECT_EQ(line.find(":CONSOLE"), std::string::npos) << line;
    EXPECT_EQ(line.find("Uncaught"), std::string::npos) << line;
  }

  // and at 1300 x 1000 the first screen shows the headline table: its top is above the fold
  // and no figure is drawn through more points than its bound, and it opens in under 2 s
  const PageMeasure m = measure_in_chromium(html, out.path() / "measure");
  ASSERT_GE(m.load_ms, 0) << "the measuring page reported nothing: " << m.raw;
  EXPECT_GT(m.polylines, 0) << m.raw;
  expect_first_screen_and_budget(m);
  std::cout << "[ measure  ] " << html.string() << ": " << m.raw << "\n";

  // and the first screen is kept as a test artifact
  const fs::path first = artifact_dir() / "report-first-screen.png";
  const std::string shot_cmd =
      chromium(profile, "--window-size=1300,1000 --screenshot=" + first.string() + " file://" +
                            html.string()) +
      " 2> " + (out.path() / "shot.log").string();
  ASSERT_EQ(std::system(shot_cmd.c_str()), 0) << shot_cmd;
  fs::copy_file(png, artifact_dir() / "report-1280x2000.png", fs::copy_options::overwrite_existing);
  EXPECT_GT(fs::file_size(first), 20000u);
}

/// The pages a reader of `report` opens and what they load: report itself, the local .html
/// pages it links to (and they link to, recursively), and every local file one of them loads
/// (src=, a stylesheet, an SVG <image>, CSS url(...)); not the files they only link to (the
/// figures/ SVGs and data/ CSVs). Bytes per file, by path relative to report's folder.
std::map<std::string, std::uintmax_t> pages_and_loads(const fs::path& report) {
  const fs::path dir = report.parent_path();
  std::map<std::string, std::uintmax_t> files;
  std::vector<std::string> todo{report.filename().string()};
  auto local = [](const std::string& url) {
    return !url.empty() && url[0] != '#' &&
           url.find(':') == std::string::npos;  // no scheme, no data:
  };
  auto strip_fragment = [](std::string url) { return url.substr(0, url.find('#')); };
  const std::regex attribute(" ([a-z:]+)=\"([^\"]*)\"");
  while (!todo.empty()) {
    const std::string name = todo.back();
    todo.pop_back();
    if (files.count(name)) continue;
    const fs::path path = dir / name;
    if (!fs::exists(path)) {
      ADD_FAILURE() << path << " is linked to or loaded but does not exist";
      continue;
    }
    files[name] = fs::file_size(path);
    if (path.extension() != ".html") continue;
    const std::string text = read_text(path);
    // Tag by tag: a link to a page (<a href="x.html">) or a load (src=, <link href>, <image
    // href>, <object data>).
    for (auto lt = text.find('<'); lt != std::string::npos; lt = text.find('<', lt + 1)) {
      const auto gt = text.find('>', lt);
      if (gt == std::string::npos) break;
      const std::string tag = text.substr(lt, gt - lt);
      const std::string tag_name = tag.substr(1, tag.find_first_of(" \n/", 1) - 1);
      if (tag.find('=') == std::string::npos) continue;
      for (std::sregex_iterator it(tag.begin(), tag.end(), attribute), e; it != e; ++it) {
        const std::string key = (*it)[1], url = strip_fragment((*it)[2]);
        if (!local((*it)[2])) continue;
        const bool page = tag_name == "a" && key == "href" && fs::path(url).extension() == ".html";
        const bool load = key == "src" || (tag_name == "link" && key == "href") ||
                          (tag_name == "image" && (key == "href" || key == "xlink:href")) ||
                          (tag_name == "object" && key == "data");
        if (page || load) todo.push_back(url);
      }
    }
    for (auto u = text.find("url("); u != std::string::npos; u = text.find("url(", u + 1)) {
      std::string url = text.substr(u + 4, text.find(')', u) - u - 4);
      if (!url.empty() && (url.front() == '"' || url.front() == '\''))
        url = url.substr(1, url.size() - 2);
      if (local(url)) todo.push_back(strip_fragment(url));
    }
  }
  return files;
}

// The main job's report (README's Quick start: the thesis pack x 30 seeds), when one is named by
// RIG_MAIN_JOB_REPORT (a report.html; the ctest fixture main_job makes one in the build folder,
// docs/report.md says how to make one by hand): its pages and what they load under 5 MB in all,
// its headline table above the fold and every page open in Chromium in under 2 s.
TEST(ReportInChromium, MainJobReportIsSmallAndOpensFast) {
  const char* env = std::getenv("RIG_MAIN_JOB_REPORT");
  if (!env || !*env)
    GTEST_SKIP() << "RIG_MAIN_JOB_REPORT is not set (docs/report.md, \"Size and speed\")";
  if (!fs::exists(kChromium)) GTEST_SKIP() << kChromium << " is not installed";
  const fs::path html = env;
  ASSERT_TRUE(fs::exists(html)) << html;
  const auto files = pages_and_loads(html);
  std::uintmax_t total = 0;
  std::ostringstream sizes;
  for (const auto& [name, bytes] : files) total += bytes, sizes << ' ' << name << ' ' << bytes;
  // the report and the two pages it links to, at least
  for (const char* page : {"report.html", "statistics.html", "runs.html"})
    EXPECT_TRUE(files.count(page)) << page;
  EXPECT_LT(total, 5u * 1000 * 1000) << sizes.str();
  std::cout << "[ measure  ] " << html.parent_path().string() << ":" << sizes.str() << "; total "
            << total << " bytes\n";
  rig_test::TempDir work("rig-report-main-job");
  // Each page is loaded up to three times, until once in under 2 s: another process on the
  // machine can only add to a load's time, a page too slow to open fails all three.
  auto fastest_of_three = [&](const fs::path& page) {
    PageMeasure best;
    for (int k = 0; k < 3 && !(best.layout_ms >= 0 && best.layout_ms < kMaxLayoutMs); ++k) {
      const PageMeasure m = measure_in_chromium(
          page, work.path() / ("measure-" + page.stem().string() + "-" + std::to_string(k)));
      std::cout << "[ measure  ] " << page.string() << ": " << m.raw << "\n";
      if (m.layout_ms >= 0 && (best.layout_ms < 0 || m.layout_ms < best.layout_ms)) best = m;
    }
    return best;
  };
  const PageMeasure m = fastest_of_three(html);
  ASSERT_GE(m.load_ms, 0) << m.raw;
  expect_first_screen_and_budget(m);
  // and the other pages open as fast
  for (const auto& [name, bytes] : files) {
    if (name == html.filename().string() || fs::path(name).extension() != ".html") continue;
    const PageMeasure p = fastest_of_three(html.parent_path() / name);
    ASSERT_GE(p.load_ms, 0) << name << ": " << p.raw;
    EXPECT_LT(p.layout_ms, kMaxLayoutMs) << name << ": " << p.raw;
  }
  const fs::path first = artifact_dir() / "main-job-first-screen.png";
  const std::string shot_cmd =
      chromium(work.path() / "profile", "--window-size=1300,1000 --screenshot=" + first.string() +
                                            " file://" + html.string()) +
      " 2> " + (work.path() / "shot.log").string();
  EXPECT_EQ(std::system(shot_cmd.c_str()), 0) << shot_cmd;
}

}  // namespace
