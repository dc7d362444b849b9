#include "arguments.h"

#include <cstdio>

#include "facelab/error.h"

namespace facelab::cli {

Arguments::Arguments(const std::vector<std::string>& args, const std::set<std::string>& valued,
                     const std::set<std::string>& flags) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) != 0 || a == "--") {
      positional_.push_back(a);
      continue;
    }
    std::string name = a.substr(2);
    std::optional<std::string> inline_value;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    if (flags.count(name)) {
      if (inline_value) throw Error(ErrorKind::kUsage, "option --" + name + " takes no value");
      flags_.insert(name);
    } else if (valued.count(name)) {
      if (inline_value) {
        values_[name] = *inline_value;
      } else if (i + 1 < args.size()) {
        values_[name] = args[++i];
      } else {
        throw Error(ErrorKind::kUsage, "option --" + name + " needs a value");
      }
    } else {
      throw Error(ErrorKind::kUsage, "unknown option --" + name + " (see --help)");
    }
  }
}

const std::string& Arguments::one_positional(const std::string& what) const {
  if (positional_.empty()) throw Error(ErrorKind::kUsage, "missing " + what + " (see --help)");
  if (positional_.size() > 1)
    throw Error(ErrorKind::kUsage, "expected one " + what + ", got " + std::to_string(positional_.size()) +
                                       " arguments");
  return positional_.front();
}

std::optional<std::string> Arguments::value(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string Arguments::value_or(const std::string& name, const std::string& fallback) const {
  return value(name).value_or(fallback);
}

int Arguments::int_or(const std::string& name, int fallback) const {
  const auto v = value(name);
  if (!v) return fallback;
  try {
    std::size_t used = 0;
    const int n = std::stoi(*v, &used);
    if (used == v->size()) return n;
  } catch (const std::exception&) {
  }
  throw Error(ErrorKind::kUsage, "option --" + name + " expects an integer, got '" + *v + "'");
}

double Arguments::number_or(const std::string& name, double fallback) const {
  const auto v = value(name);
  if (!v) return fallback;
  try {
    std::size_t used = 0;
    const double x = std::stod(*v, &used);
    if (used == v->size()) return x;
  } catch (const std::exception&) {
  }
  throw Error(ErrorKind::kUsage, "option --" + name + " expects a number, got '" + *v + "'");
}

std::optional<std::array<int, 2>> Arguments::frame_range(const std::string& name) const {
  const auto text = value(name);
  if (!text) return std::nullopt;
  int first = 0, last = 0;
  char dash = 0, tail = 0;
  const int read = std::sscanf(text->c_str(), "%d%c%d%c", &first, &dash, &last, &tail);
  if (read == 1) return std::array<int, 2>{first, first};
  if (read != 3 || dash != '-' || first > last)
    throw Error(ErrorKind::kUsage,
                "--" + name + " " + *text + ": expected A-B with A <= B (or one frame number)");
  return std::array<int, 2>{first, last};
}

}  // namespace facelab::cli
