#pragma once
// Diagnostics of the YAML loaders (scenarios, log formats): what is wrong, at which file, line
// and column, and whose fault it is.
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace rig::scenario {

/// Who is at fault: the scenario (fix the file), the system (the file cannot be read), or a
/// YAML feature the loader refuses on purpose (anchors, aliases, several documents).
enum class ErrorKind { kInvalidInput, kSystemFailure, kNotSupported };

/// One problem with a scenario, at a place in a file (line and column 1-based; 0 = unknown).
struct Diagnostic {
  ErrorKind kind = ErrorKind::kInvalidInput;
  std::string file;
  int line = 0;
  int column = 0;
  std::string message;  ///< what is wrong and what is allowed
  /// "FILE:LINE:COL: error: MESSAGE", the format compilers use (parts that are 0 are left out).
  std::string to_string() const;
};

/// Every diagnostic's to_string(), one per line (no newline after the last).
std::string to_string(const std::vector<Diagnostic>& diagnostics);

/// Either a value or the list of diagnostics (never empty) that prevented it.
template <typename T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(std::vector<Diagnostic> errors)
      : v_(std::move(errors)) {}  // NOLINT(google-explicit-constructor)
  bool ok() const { return std::holds_alternative<T>(v_); }
  explicit operator bool() const { return ok(); }
  const T& value() const& { return std::get<T>(v_); }
  T& value() & { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  /// The diagnostics; empty when ok().
  const std::vector<Diagnostic>& errors() const {
    static const std::vector<Diagnostic> none;
    return ok() ? none : std::get<std::vector<Diagnostic>>(v_);
  }

 private:
  std::variant<T, std::vector<Diagnostic>> v_;
};

/// Levenshtein distance (insertions, deletions, substitutions), for "did you mean" hints.
std::size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace rig::scenario
