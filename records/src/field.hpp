// The readers' common step: a key of a JSON object as the type its schema says, or a
// RecordError naming where (file, entry) and the key.
#pragma once

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "ffrig/records/record_error.hpp"

namespace ffrig::records::detail {

// The value of `key` in object `j` as T; RecordError saying where when it is absent or of
// another type.
template <typename T>
T field(const nlohmann::json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) throw RecordError(fmt::format("{}: no \"{}\"", where, key));
  try {
    return it->get<T>();
  } catch (const nlohmann::json::exception&) {
    throw RecordError(
        fmt::format("{}: \"{}\" is {}, not what the schema says", where, key, it->type_name()));
  }
}

// A key whose value may be null (the schema's ["T", "null"]): none for null.
template <typename T>
std::optional<T> nullable(const nlohmann::json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) throw RecordError(fmt::format("{}: no \"{}\"", where, key));
  if (it->is_null()) return std::nullopt;
  return field<T>(j, key, where);
}

// A number the writer may have written as null: nlohmann-json writes a NaN or an infinity so
// (JSON has neither); read back as NaN.
inline double number_or_nan(const nlohmann::json& x, const std::string& where) {
  if (x.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!x.is_number()) throw RecordError(fmt::format("{}: {} is not a number", where, x.dump()));
  return x.get<double>();
}

// The number at `key`, null read as NaN (number_or_nan); RecordError if there is none.
inline double number(const nlohmann::json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) throw RecordError(fmt::format("{}: no \"{}\"", where, key));
  return number_or_nan(*it, fmt::format("{}: \"{}\"", where, key));
}

// A file's text as a JSON object; RecordError naming `where` if it is not JSON or no object.
inline nlohmann::json parse_object(const std::string& text, const std::string& where) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw RecordError(fmt::format("{}: not JSON: {}", where, e.what()));
  }
  if (!j.is_object()) throw RecordError(fmt::format("{}: not an object", where));
  return j;
}

}  // namespace ffrig::records::detail
