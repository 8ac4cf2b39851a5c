#include "rig/scenario/yaml_reader.h"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/parser.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>

namespace rig::scenario {

std::string to_string(const std::vector<Diagnostic>& diagnostics) {
  std::string all;
  for (const Diagnostic& d : diagnostics) {
    if (!all.empty()) all += '\n';
    all += d.to_string();
  }
  return all;
}

std::string Diagnostic::to_string() const {
  std::string s = file.empty() ? std::string("<scenario>") : file;
  if (line > 0) {
    s += ":" + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
  }
  return s + ": error: " + message;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

namespace yaml {

namespace {

struct TooDeep {
  YAML::Mark mark;
};

class TreeBuilder : public YAML::EventHandler {
 public:
  TreeBuilder(Diagnostics& diag, int max_depth) : diag_(diag), max_depth_(max_depth) {}

  void OnDocumentStart(const YAML::Mark&) override { stack_.clear(); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    check_anchor(mark, anchor);
    Node n;
    n.mark = mark;
    add(std::move(n));
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    diag_.add(mark,
              "YAML aliases (*name) are not supported: they let a small file expand into a huge "
              "one; write the value out in full",
              ErrorKind::kNotSupported);
    Node n;
    n.mark = mark;
    add(std::move(n));
  }
  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                const std::string& value) override {
    check_anchor(mark, anchor);
    Node n;
    n.kind = Node::Kind::kScalar;
    n.mark = mark;
    n.value = value;
    n.plain = tag != "!";  // yaml-cpp tags quoted scalars "!" and plain ones "?"
    if (n.plain &&
        (value.empty() || value == "~" || value == "null" || value == "Null" || value == "NULL")) {
      n.kind = Node::Kind::kNull;
    }
    add(std::move(n));
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(mark, anchor, Node::Kind::kSequence);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(mark, anchor, Node::Kind::kMap);
  }
  void OnMapEnd() override { close(); }
  void OnAnchor(const YAML::Mark& mark, const std::string& name) override {
    diag_.add(mark,
              "YAML anchors (&" + name +
                  ") are not supported: the loader refuses anchors and aliases so that a small "
                  "file cannot expand into a huge one; write each value out in full",
              ErrorKind::kNotSupported);
    anchor_reported_ = true;
  }

  std::optional<Node> take_root() { return std::move(root_); }

 private:
  struct Frame {
    Node node;
    bool want_key = true;  ///< in a map: the next node is a key
    std::string key;
    YAML::Mark key_mark;
  };

  void check_anchor(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (anchor != YAML::NullAnchor && !anchor_reported_) {
      diag_.add(mark, "YAML anchors are not supported: write each value out in full",
                ErrorKind::kNotSupported);
    }
    anchor_reported_ = false;
  }
  void open(const YAML::Mark& mark, YAML::anchor_t anchor, Node::Kind kind) {
    check_anchor(mark, anchor);
    if (static_cast<int>(stack_.size()) >= max_depth_) throw TooDeep{mark};
    Frame f;
    f.node.kind = kind;
    f.node.mark = mark;
    stack_.push_back(std::move(f));
  }
  void close() {
    Node n = std::move(stack_.back().node);
    stack_.pop_back();
    add(std::move(n));
  }
  void add(Node n) {
    if (stack_.empty()) {
      root_ = std::move(n);
      return;
    }
    Frame& f = stack_.back();
    if (f.node.kind == Node::Kind::kSequence) {
      f.node.children.push_back(std::move(n));
      return;
    }
    if (f.want_key) {
      f.want_key = false;
      f.key_mark = n.mark;
      if (n.kind != Node::Kind::kScalar) {
        diag_.add(n.mark, std::string("a key must be a name, not ") + kind_name(n));
        f.key = "\x01";  // never a known key; the entry is skipped below
      } else {
        f.key = n.value;
      }
      return;
    }
    f.want_key = true;
    if (f.key == "\x01") return;
    for (const Node& e : f.node.children) {
      if (e.key == f.key) {
        diag_.add(f.key_mark, "duplicate key '" + f.key + "' (first given at line " +
                                  std::to_string(e.key_mark.line + 1) + ")");
        return;
      }
    }
    n.key = f.key;
    n.key_mark = f.key_mark;
    f.node.children.push_back(std::move(n));
  }

  Diagnostics& diag_;
  int max_depth_;
  std::vector<Frame> stack_;
  std::optional<Node> root_;
  bool anchor_reported_ = false;
};

// ---------------------------------------------------------------- scalar parsing

}  // namespace

const char* kind_name(const Node& n) {
  switch (n.kind) {
    case Node::Kind::kNull:
      return "nothing (null)";
    case Node::Kind::kScalar:
      return n.plain ? "a scalar" : "a quoted string";
    case Node::Kind::kSequence:
      return "a list";
    case Node::Kind::kMap:
      return "a map";
  }
  return "?";
}

std::vector<Diagnostic> Diagnostics::take_sorted() {
  std::vector<Diagnostic> list = take();
  std::stable_sort(list.begin(), list.end(), [](const Diagnostic& a, const Diagnostic& b) {
    return std::pair(a.line, a.column) < std::pair(b.line, b.column);
  });
  return list;
}

std::optional<Node> parse_tree(std::string_view text, Diagnostics& diag, int max_depth,
                               std::string_view depth_note) {
  std::optional<Node> root;
  std::istringstream in{std::string(text)};
  TreeBuilder builder(diag, max_depth);
  try {
    YAML::Parser parser(in);
    if (parser.HandleNextDocument(builder)) {
      root = builder.take_root();
      TreeBuilder second(diag, max_depth);
      if (parser.HandleNextDocument(second)) {
        diag.add(YAML::Mark::null_mark(),
                 "the file holds more than one YAML document (allowed: one)",
                 ErrorKind::kNotSupported);
      }
    }
  } catch (const TooDeep& e) {
    diag.add(e.mark,
             "the document nests deeper than " + std::to_string(max_depth) +
                 " levels of maps and lists (" + std::string(depth_note) + ")",
             ErrorKind::kNotSupported);
    return std::nullopt;
  } catch (const YAML::DeepRecursion& e) {
    diag.add(e.mark, "the document nests too deeply for the YAML parser", ErrorKind::kNotSupported);
    return std::nullopt;
  } catch (const YAML::Exception& e) {
    diag.add(e.mark, "YAML syntax error: " + e.msg);
    return std::nullopt;
  }
  return root;
}

std::string join(const std::vector<std::string>& v, std::string_view sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : std::string(sep)) + s;
  return out;
}

std::string fmt_num(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

/// The closest candidate within a distance that still looks like a typo, or "".
std::string suggestion(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  const std::size_t allowed = std::max<std::size_t>(2, word.size() / 3);
  return best_d <= allowed ? best : std::string();
}

std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates) {
  const std::string s = suggestion(word, candidates);
  return s.empty() ? std::string() : "; did you mean '" + s + "'?";
}

NumberError parse_double(const std::string& text, double& out) {
  std::string_view t = text;
  static const std::vector<std::string> non_finite = {
      ".nan",  ".NaN",  ".NAN",  ".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF",
      "-.inf", "-.Inf", "-.INF", "nan",  "NaN",  "inf",  "-inf",  "+inf",  "infinity"};
  if (std::find(non_finite.begin(), non_finite.end(), text) != non_finite.end())
    return NumberError::kNonFinite;
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty() || !(std::isdigit(static_cast<unsigned char>(t.front())) || t.front() == '-' ||
                     t.front() == '.')) {
    return NumberError::kNotANumber;
  }
  const auto r = std::from_chars(t.data(), t.data() + t.size(), out, std::chars_format::general);
  if (r.ec == std::errc::result_out_of_range) return NumberError::kOutOfRange;
  if (r.ec != std::errc() || r.ptr != t.data() + t.size()) return NumberError::kNotANumber;
  if (!std::isfinite(out)) return NumberError::kNonFinite;
  if (std::abs(out) > kHugeNumber) return NumberError::kOutOfRange;
  return NumberError::kNone;
}

/// An interval of allowed values, in the YAML key's unit.
Range make_range(double lo, double hi, bool lo_open, bool hi_open) {
  Range r;
  r.lo = lo;
  r.hi = hi;
  r.lo_open = lo_open;
  r.hi_open = hi_open;
  return r;
}
Range closed(double lo, double hi) { return make_range(lo, hi, false, false); }
Range positive(double hi) { return make_range(0.0, hi, true, false); }
Range non_negative(double hi) { return make_range(0.0, hi, false, false); }

MapReader::MapReader(Reader& r, const Node* node, std::string what, std::vector<std::string> known)
    : r_(r), node_(r.expect_map(node, what)), what_(std::move(what)) {
  if (node_ == nullptr) return;
  for (const Node& c : node_->children) {
    if (std::find(known.begin(), known.end(), c.key) != known.end()) continue;
    r_.error(c.key_mark, "unknown key '" + c.key + "' in " + what_ + did_you_mean(c.key, known) +
                             " (allowed: " + join(known) + ")");
  }
}

void MapReader::missing(const std::string& key) {
  r_.error(mark(), what_ + " needs the key '" + key + "'");
}

const Node* MapReader::value_of(const std::string& key, bool required) {
  if (node_ == nullptr) return nullptr;
  const Node* n = find(key);
  if (n == nullptr) {
    if (required) missing(key);
    return nullptr;
  }
  return n;
}

bool MapReader::number(const std::string& key, double& out, Range range, double scale,
                       bool required) {
  const Node* n = value_of(key, required);
  if (n == nullptr) return false;
  double x = 0.0;
  NumberError e = NumberError::kNotANumber;
  if (n->kind == Node::Kind::kScalar && n->plain) e = parse_double(n->value, x);
  switch (e) {
    case NumberError::kNone:
      break;
    case NumberError::kNotANumber:
      r_.error(n->mark, what_ + ": " + key + " must be a number, found " +
                            (n->kind == Node::Kind::kScalar ? "'" + n->value + "'"
                                                            : std::string(kind_name(*n))) +
                            " (allowed: " + range.describe(key) + ")");
      return false;
    case NumberError::kNonFinite:
      r_.error(n->mark, what_ + ": " + key + " must be a finite number, found '" + n->value +
                            "' (allowed: " + range.describe(key) + ")");
      return false;
    case NumberError::kOutOfRange:
      r_.error(n->mark, what_ + ": " + key + " = " + n->value +
                            " is too large (no value may exceed " + fmt_num(kHugeNumber) +
                            " in magnitude; allowed: " + range.describe(key) + ")");
      return false;
  }
  if (!range.contains(x)) {
    r_.error(n->mark, what_ + ": " + key + " = " + n->value +
                          " is out of range (allowed: " + range.describe(key) + ")");
    return false;
  }
  out = x * scale;
  return true;
}

bool MapReader::integer(const std::string& key, int& out, Range range, bool required) {
  const Node* n = value_of(key, required);
  if (n == nullptr) return false;
  long long v = 0;
  bool ok = n->kind == Node::Kind::kScalar && n->plain && !n->value.empty();
  if (ok) {
    const char* b = n->value.data();
    const char* e = b + n->value.size();
    if (*b == '+') ++b;
    const auto r = std::from_chars(b, e, v);
    ok = r.ec == std::errc() && r.ptr == e;
  }
  if (!ok) {
    r_.error(n->mark, what_ + ": " + key + " must be a whole number, found " +
                          (n->kind == Node::Kind::kScalar ? "'" + n->value + "'"
                                                          : std::string(kind_name(*n))) +
                          " (allowed: " + range.describe(key) + ")");
    return false;
  }
  const double x = static_cast<double>(v);
  if (!range.contains(x)) {
    r_.error(n->mark, what_ + ": " + key + " = " + n->value +
                          " is out of range (allowed: " + range.describe(key) + ")");
    return false;
  }
  out = static_cast<int>(v);
  return true;
}

bool MapReader::unsigned64(const std::string& key, std::uint64_t& out) {
  const Node* n = value_of(key, false);
  if (n == nullptr) return false;
  std::uint64_t v = 0;
  bool ok = n->kind == Node::Kind::kScalar && n->plain && !n->value.empty();
  if (ok) {
    const auto r = std::from_chars(n->value.data(), n->value.data() + n->value.size(), v);
    ok = r.ec == std::errc() && r.ptr == n->value.data() + n->value.size();
  }
  if (!ok) {
    r_.error(
        n->mark,
        what_ + ": " + key + " must be a whole number from 0 to 18446744073709551615, found " +
            (n->kind == Node::Kind::kScalar ? "'" + n->value + "'" : std::string(kind_name(*n))));
    return false;
  }
  out = v;
  return true;
}

bool MapReader::boolean(const std::string& key, bool& out) {
  const Node* n = value_of(key, false);
  if (n == nullptr) return false;
  if (n->kind == Node::Kind::kScalar && n->plain && (n->value == "true" || n->value == "false")) {
    out = n->value == "true";
    return true;
  }
  r_.error(n->mark, what_ + ": " + key + " must be true or false, found " +
                        (n->kind == Node::Kind::kScalar ? "'" + n->value + "'"
                                                        : std::string(kind_name(*n))));
  return false;
}

bool MapReader::text(const std::string& key, std::string& out, bool required, bool non_empty) {
  const Node* n = value_of(key, required);
  if (n == nullptr) return false;
  if (n->kind != Node::Kind::kScalar || (non_empty && n->value.empty())) {
    r_.error(n->mark, what_ + ": " + key + " must be " + (non_empty ? "a non-empty " : "a ") +
                          "string, found " + kind_name(*n));
    return false;
  }
  out = n->value;
  return true;
}

const Node* MapReader::child(const std::string& key, Node::Kind kind, bool required) {
  const Node* n = value_of(key, required);
  if (n == nullptr) return nullptr;
  if (n->kind == kind) return n;
  r_.error(n->mark, what_ + ": " + key + " must be " +
                        (kind == Node::Kind::kMap ? "a map of keys" : "a list") + ", found " +
                        kind_name(*n));
  return nullptr;
}

}  // namespace yaml
}  // namespace rig::scenario
