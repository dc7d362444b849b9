#include "arguments.h"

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

}  // namespace facelab::cli
