#pragma once
// One row of docs/reliability.md per fault or bad input tried, written by the test that tried it.
//
// When the environment variable RIG_RELIABILITY_LOG names a file, record_outcome() appends one
// tab-separated line to it: area, case, trials, outcome, PASS|FAIL.
// tests/tools/reliability_table.sh runs the suites with it set and turns the lines into the
// Markdown table of docs/reliability.md, so the table says what the last run observed, not what
// someone typed.
//
// Call it with the outcome the test measured (a count, a time, the error text), after the
// assertions on it, and pass `pass` = the assertions' verdict (e.g. !HasFailure()).
#include <cstdlib>
#include <fstream>
#include <string>

namespace rig_test {

inline std::string reliability_cell(std::string s) {
  for (char& c : s)
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";  // a Markdown table cell
    else
      out += c;
  }
  return out;
}

/// Appends one outcome row to $RIG_RELIABILITY_LOG (nothing when it is unset).
/// area: "fault", "bad input", "fuzz" or "soak"; what: the fault or input tried;
/// trials: how many times it was tried in this test; outcome: what was observed.
inline void record_outcome(const std::string& area, const std::string& what, long trials,
                           const std::string& outcome, bool pass) {
  const char* path = std::getenv("RIG_RELIABILITY_LOG");
  if (!path || !*path) return;
  std::ofstream f(path, std::ios::app);
  f << reliability_cell(area) << '\t' << reliability_cell(what) << '\t' << trials << '\t'
    << reliability_cell(outcome) << '\t' << (pass ? "PASS" : "FAIL") << '\n';
}

}  // namespace rig_test
