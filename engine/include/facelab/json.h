// Reading FaceLab's JSON files (DESIGN.md §8): typed access whose errors name the file and the dotted key,
// unknown keys reported as warnings, and number formatting that round-trips doubles.
#pragma once

#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "facelab/error.h"

namespace facelab::json {

using Value = nlohmann::json;

// Parses `path`; a syntax error is Error(kParse) naming the file and the byte offset.
Value parse_file(const std::filesystem::path& path);
Value parse_text(const std::string& text, const std::string& origin);

// Serialises with 2-space indent; doubles keep 17 significant digits (nlohmann's default round-trips).
std::string dump(const Value& value);

// Checks `format` is "<name>/<major>" with the expected name and major; throws Error(kFormat) otherwise.
void expect_format(const Value& doc, const std::string& file, const std::string& name, int major);

// One JSON object inside a file. Every accessor that fails throws Error(kFormat) with file() = the file
// and key() = the dotted path ("plates.frames[1]"), so the message says exactly what to fix.
class Object {
 public:
  // Throws if `value` is not an object.
  Object(const Value& value, std::string file, std::string path = "");

  bool has(const std::string& key) const;
  const Value& raw(const std::string& key) const;  // required key of any type

  template <typename T>
  T get(const std::string& key) const;  // required
  template <typename T>
  T get_or(const std::string& key, T fallback) const;  // optional; null counts as absent
  template <typename T>
  std::optional<T> get_optional(const std::string& key) const;

  Object object(const std::string& key) const;
  std::optional<Object> optional_object(const std::string& key) const;
  std::vector<Object> objects(const std::string& key) const;  // required array of objects

  // Logs a warning for every key that is not in `known`.
  void warn_unknown(std::initializer_list<const char*> known) const;

  std::string key_path(const std::string& key) const;
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const Value& value() const { return *value_; }
  Error error(const std::string& key, const std::string& message) const;

 private:
  template <typename T>
  T convert(const Value& v, const std::string& key) const;

  const Value* value_;
  std::string file_;
  std::string path_;
};


template <typename T>
T Object::convert(const Value& v, const std::string& key) const {
  if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) throw error(key, "expected true or false");
    return v.get<bool>();
  } else if constexpr (std::is_integral_v<T>) {
    if (!v.is_number_integer()) throw error(key, "expected an integer");
    return v.get<T>();
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!v.is_number()) throw error(key, "expected a number");
    return v.get<T>();
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!v.is_string()) throw error(key, "expected a string");
    return v.get<std::string>();
  } else {
    // std::vector<U> of the scalar types above.
    using U = typename T::value_type;
    if (!v.is_array()) throw error(key, "expected an array");
    T out;
    out.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      out.push_back(convert<U>(v[i], key + "[" + std::to_string(i) + "]"));
    return out;
  }
}

template <typename T>
T Object::get(const std::string& key) const {
  return convert<T>(raw(key), key);
}

template <typename T>
T Object::get_or(const std::string& key, T fallback) const {
  auto it = value_->find(key);
  if (it == value_->end() || it->is_null()) return fallback;
  return convert<T>(*it, key);
}

template <typename T>
std::optional<T> Object::get_optional(const std::string& key) const {
  auto it = value_->find(key);
  if (it == value_->end() || it->is_null()) return std::nullopt;
  return convert<T>(*it, key);
}

}  // namespace facelab::json
