#include "facelab/json.h"

#include "facelab/file.h"
#include "facelab/log.h"

namespace facelab::json {

Value parse_text(const std::string& text, const std::string& origin) {
  try {
    return Value::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(ErrorKind::kParse, std::string("invalid JSON: ") + e.what()).file(origin);
  }
}

Value parse_file(const std::filesystem::path& path) {
  return parse_text(read_text_file(path), path.string());
}

std::string dump(const Value& value) { return value.dump(2) + "\n"; }

void expect_format(const Value& doc, const std::string& file, const std::string& name, int major) {
  const Object root(doc, file);
  const auto format = root.get<std::string>("format");
  const std::string expected = name + "/" + std::to_string(major);
  const auto slash = format.find('/');
  if (format.substr(0, slash) != name)
    throw root.error("format", "is '" + format + "', expected '" + expected + "'");
  if (format != expected)
    throw root.error("format", "version '" + format + "' is not supported; this FaceLab reads '" +
                                   expected + "'");
}

Object::Object(const Value& value, std::string file, std::string path)
    : value_(&value), file_(std::move(file)), path_(std::move(path)) {
  if (!value.is_object())
    throw Error(ErrorKind::kFormat, "expected an object").file(file_).key(path_.empty() ? "(top level)"
                                                                                        : path_);
}

bool Object::has(const std::string& key) const {
  auto it = value_->find(key);
  return it != value_->end() && !it->is_null();
}

const Value& Object::raw(const std::string& key) const {
  auto it = value_->find(key);
  if (it == value_->end()) throw error(key, "missing required key");
  return *it;
}

Object Object::object(const std::string& key) const { return Object(raw(key), file_, key_path(key)); }

std::optional<Object> Object::optional_object(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return object(key);
}

std::vector<Object> Object::objects(const std::string& key) const {
  const Value& v = raw(key);
  if (!v.is_array()) throw error(key, "expected an array");
  std::vector<Object> out;
  for (std::size_t i = 0; i < v.size(); ++i)
    out.emplace_back(v[i], file_, key_path(key) + "[" + std::to_string(i) + "]");
  return out;
}

void Object::warn_unknown(std::initializer_list<const char*> known) const {
  for (auto it = value_->begin(); it != value_->end(); ++it) {
    bool found = false;
    for (const char* k : known) found = found || it.key() == k;
    if (!found) log::warning(file_, ": ", key_path(it.key()), ": unknown key (ignored)");
  }
}

std::string Object::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

Error Object::error(const std::string& key, const std::string& message) const {
  return Error(ErrorKind::kFormat, message).file(file_).key(key_path(key));
}

}  // namespace facelab::json
