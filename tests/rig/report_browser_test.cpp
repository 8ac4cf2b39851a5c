// The report in a real browser: headless Chromium loads report.html from disk, takes a
// screenshot and dumps the DOM it built; the page must have its sections and figures and must
// not have logged anything to the console.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <regex>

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

TEST(ReportInChromium, LoadsWithItsSectionsAndFiguresAndLogsNoError) {
  if (!fs::exists(kChromium)) {
    GTEST_SKIP() << kChromium << " is not installed (Debian package `chromium`, which "
                 << ".ci/install-deps installs); the report was not tested in a browser";
  }
  // GIVEN a report of two exp1 runs and a shaking-table run
  const auto& runs = rig_test::shared_runs();
  rig_test::TempDir out("rig-report-browser");
  const auto made = rig_test::run_rig("report " + runs.results.string() + " --out " + out.path().string());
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
                          " --user-data-dir=" + profile.string() +
                          " --enable-logging=stderr --v=0 --window-size=1280,2000"
                          " --screenshot=" + png.string() + " --dump-dom file://" + html.string() +
                          " > " + dom.string() + " 2> " + log.string();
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
  for (const char* id : {"overview", "references", "distributions", "runs"})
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
}

}  // namespace
