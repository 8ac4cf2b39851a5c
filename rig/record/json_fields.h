#pragma once
// Checked reads of a JSON document's fields, for the record and the manifest: each error names
// the document and the field's path ("runs[3].seed") and what was expected there.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "rig/record/run_record.h"

namespace rig::record::detail {

/// Where a value sits: the document and the path to it.
struct Field {
  const nlohmann::json& j;
  const std::string& where;  ///< the file (or "record")
  std::string path;          ///< "" for the document itself

  [[noreturn]] void fail(const std::string& what) const {
    throw RecordError(where + ": field \"" + (path.empty() ? std::string("(top)") : path) +
                      "\": " + what);
  }
  std::string sub(const std::string& key) const { return path.empty() ? key : path + "." + key; }

  const nlohmann::json& object() const {
    if (!j.is_object()) fail("expected an object");
    return j;
  }
  const nlohmann::json& array() const {
    if (!j.is_array()) fail("expected an array");
    return j;
  }
  bool has(const char* key) const { return object().contains(key); }
  /// A member that must be there.
  Field at(const char* key) const {
    const auto& o = object();
    const auto it = o.find(key);
    if (it == o.end()) {
      const std::string p = sub(key);
      throw RecordError(where + ": field \"" + p + "\": missing");
    }
    return {*it, where, sub(key)};
  }
  /// A member that may be absent.
  std::optional<Field> find(const char* key) const {
    const auto& o = object();
    const auto it = o.find(key);
    if (it == o.end()) return std::nullopt;
    return Field{*it, where, sub(key)};
  }
  Field index(std::size_t i) const {
    return {array()[i], where, path + "[" + std::to_string(i) + "]"};
  }
  Field member(const std::string& key, const nlohmann::json& v) const {
    return {v, where, sub(key)};
  }

  std::string string() const {
    if (!j.is_string()) fail("expected a string");
    return j.get<std::string>();
  }
  bool boolean() const {
    if (!j.is_boolean()) fail("expected true or false");
    return j.get<bool>();
  }
  double number() const {
    if (!j.is_number()) fail("expected a number");
    return j.get<double>();
  }
  std::optional<double> number_or_null() const {
    if (j.is_null()) return std::nullopt;
    return number();
  }
  std::int64_t integer() const {
    if (!j.is_number_integer()) fail("expected an integer");
    if (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX))
      fail("integer too large");
    return j.get<std::int64_t>();
  }
  int int32() const {
    const std::int64_t v = integer();
    if (v < INT32_MIN || v > INT32_MAX) fail("integer out of range");
    return static_cast<int>(v);
  }
  std::uint64_t unsigned_integer() const {
    if (j.is_number_unsigned()) return j.get<std::uint64_t>();
    if (!j.is_number_integer() || j.get<std::int64_t>() < 0) fail("expected an integer >= 0");
    return static_cast<std::uint64_t>(j.get<std::int64_t>());
  }
};

inline nlohmann::json number_or_null(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

/// Reads a JSON file; RecordError with the parser's line and column.
nlohmann::json read_json_file(const std::filesystem::path& file);

/// schema and schema_version of a document, checked.
void check_schema(const Field& top, const char* schema, int version);

}  // namespace rig::record::detail
