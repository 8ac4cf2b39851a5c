#pragma once
// The YAML reading layer shared by the loaders of scenarios and log formats: a document tree
// that keeps the line and column of every node and key, built from parser events so that depth,
// anchors and aliases are refused before anything expands, and typed readers of maps that report
// unknown keys (with a "did you mean"), wrong types and values out of range at the value's mark.
#include <yaml-cpp/mark.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "rig/scenario/diagnostic.h"

namespace rig::scenario::yaml {

/// Any number beyond this magnitude is a typo or an attack, whatever the field.
inline constexpr double kHugeNumber = 1e9;

/// One node of the document, with where it (and, for a map entry, its key) came from.
struct Node {
  enum class Kind { kNull, kScalar, kSequence, kMap };
  Kind kind = Kind::kNull;
  std::string value;  ///< scalar text
  bool plain = true;  ///< an unquoted scalar (numbers and booleans must be plain)
  YAML::Mark mark;    ///< where the node starts
  std::string key;    ///< for a map entry: its key
  YAML::Mark key_mark;
  std::vector<Node> children;  ///< sequence items, or map entries (key + value)
};

/// "a list", "a map", ... for messages.
const char* kind_name(const Node& n);

/// Collects diagnostics for one file, up to a maximum count.
class Diagnostics {
 public:
  Diagnostics(std::string file, std::size_t max) : file_(std::move(file)), max_(max) {}
  void add(const YAML::Mark& m, std::string message, ErrorKind kind = ErrorKind::kInvalidInput) {
    if (list_.size() >= max_) return;
    Diagnostic d;
    d.kind = kind;
    d.file = file_;
    if (!m.is_null()) {
      d.line = m.line + 1;  // yaml-cpp marks are 0-based
      d.column = m.column + 1;
    }
    d.message = std::move(message);
    list_.push_back(std::move(d));
  }
  bool empty() const { return list_.empty(); }
  std::size_t size() const { return list_.size(); }
  std::vector<Diagnostic> take() { return std::move(list_); }
  /// The diagnostics in file order, as a compiler reports them (one without a place first).
  std::vector<Diagnostic> take_sorted();
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::size_t max_;
  std::vector<Diagnostic> list_;
};

/// Parses one YAML document into a tree. Syntax errors, anchors, aliases, duplicate keys,
/// several documents and nesting deeper than max_depth are reported to `diag`; `depth_note`
/// completes the depth message (e.g. "the scenario schema needs at most 5"). Returns the root
/// (absent when the text could not be parsed).
std::optional<Node> parse_tree(std::string_view text, Diagnostics& diag, int max_depth,
                               std::string_view depth_note);

std::string join(const std::vector<std::string>& v, std::string_view sep = ", ");
std::string fmt_num(double x);
/// The closest candidate within a distance that still looks like a typo, or "".
std::string suggestion(std::string_view word, const std::vector<std::string>& candidates);
/// "; did you mean 'X'?" or "".
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

enum class NumberError { kNone, kNotANumber, kNonFinite, kOutOfRange };
/// A YAML plain scalar as a finite double of magnitude at most kHugeNumber.
NumberError parse_double(const std::string& text, double& out);

/// An interval of allowed values, in the YAML key's unit.
struct Range {
  double lo = -kHugeNumber;
  double hi = kHugeNumber;
  bool lo_open = false;
  bool hi_open = false;
  std::string
      limit_from;  ///< where the upper limit comes from, e.g. "tables.linear.x.max_speed_mps"
  Range from(std::string key) const {
    Range r = *this;
    r.limit_from = std::move(key);
    return r;
  }
  bool contains(double x) const {
    return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  std::string describe(const std::string& name) const {
    return fmt_num(lo) + (lo_open ? " < " : " <= ") + name + (hi_open ? " < " : " <= ") +
           fmt_num(hi) + (limit_from.empty() ? "" : ", the limit of " + limit_from);
  }
};
Range make_range(double lo, double hi, bool lo_open, bool hi_open);
Range closed(double lo, double hi);
Range positive(double hi);
Range non_negative(double hi = kHugeNumber);

class Reader {
 public:
  explicit Reader(Diagnostics& d) : diag(d) {}
  Diagnostics& diag;
  void error(const YAML::Mark& m, std::string message) { diag.add(m, std::move(message)); }
  /// Checks that `n` is a map; nullptr (reported) otherwise.
  const Node* expect_map(const Node* n, const std::string& what) {
    if (n == nullptr) return nullptr;
    if (n->kind == Node::Kind::kMap) return n;
    error(n->mark, what + " must be a map of keys, found " + kind_name(*n));
    return nullptr;
  }
};

/// One map of the schema: reports unknown keys (with a suggestion) on construction, and reads
/// typed values, reporting wrong types and values out of range at the value's mark.
class MapReader {
 public:
  MapReader(Reader& r, const Node* node, std::string what, std::vector<std::string> known);
  bool valid() const { return node_ != nullptr; }
  const Node* find(std::string_view key) const {
    if (node_ == nullptr) return nullptr;
    for (const Node& c : node_->children) {
      if (c.key == key) return &c;
    }
    return nullptr;
  }
  bool has(std::string_view key) const { return find(key) != nullptr; }
  const YAML::Mark& mark() const { return node_ != nullptr ? node_->mark : null_mark_; }
  const YAML::Mark& mark_of(std::string_view key) const {
    const Node* n = find(key);
    return n != nullptr ? n->mark : mark();
  }
  const std::string& what() const { return what_; }

  /// A number in the key's unit, converted to SI by `scale`. Untouched when absent or invalid.
  bool number(const std::string& key, double& out, Range range, double scale = 1.0,
              bool required = false);
  bool integer(const std::string& key, int& out, Range range, bool required = false);
  bool unsigned64(const std::string& key, std::uint64_t& out);
  bool boolean(const std::string& key, bool& out);
  bool text(const std::string& key, std::string& out, bool required = false, bool non_empty = true);
  template <typename T>
  bool choice(const std::string& key, T& out, const std::vector<std::pair<std::string, T>>& options,
              bool required = false);
  /// A nested node of the given kind, or nullptr (absent, or reported as the wrong kind).
  const Node* child(const std::string& key, Node::Kind kind, bool required = false);
  void missing(const std::string& key);

 private:
  const Node* value_of(const std::string& key, bool required);
  Reader& r_;
  const Node* node_;
  std::string what_;
  YAML::Mark null_mark_ = YAML::Mark::null_mark();
};

template <typename T>
bool MapReader::choice(const std::string& key, T& out,
                       const std::vector<std::pair<std::string, T>>& options, bool required) {
  const Node* n = value_of(key, required);
  if (n == nullptr) return false;
  std::vector<std::string> names;
  for (const auto& o : options) names.push_back(o.first);
  if (n->kind == Node::Kind::kScalar) {
    for (const auto& o : options) {
      if (o.first == n->value) {
        out = o.second;
        return true;
      }
    }
  }
  const std::string found =
      n->kind == Node::Kind::kScalar ? "'" + n->value + "'" : std::string(kind_name(*n));
  r_.error(n->mark,
           what_ + ": " + key + " " + found + " is not one of " + join(names) +
               (n->kind == Node::Kind::kScalar ? did_you_mean(n->value, names) : std::string()));
  return false;
}

}  // namespace rig::scenario::yaml
