// Command-line parsing for facelab_batch: positionals and `--name value` / `--flag` options, checked against
// what each subcommand declares, so a typo is an error that names it rather than a silently ignored option.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace facelab::cli {

class Arguments {
 public:
  // `args` excludes the program and subcommand names. `valued` options take the next argument (or
  // `--name=value`); `flags` take none. Anything else starting with "--" is Error(kUsage).
  Arguments(const std::vector<std::string>& args, const std::set<std::string>& valued,
            const std::set<std::string>& flags);

  const std::vector<std::string>& positional() const { return positional_; }
  // The single positional argument `what` names; Error(kUsage) "missing <what>" when absent or repeated.
  const std::string& one_positional(const std::string& what) const;

  bool flag(const std::string& name) const { return flags_.count(name) > 0; }
  std::optional<std::string> value(const std::string& name) const;
  std::string value_or(const std::string& name, const std::string& fallback) const;
  int int_or(const std::string& name, int fallback) const;  // Error(kUsage) when not an integer
  double number_or(const std::string& name, double fallback) const;  // Error(kUsage) when not a number
  // An inclusive frame range "A-B" (or one frame "A"); Error(kUsage) when malformed or A > B.
  std::optional<std::array<int, 2>> frame_range(const std::string& name) const;

 private:
  std::vector<std::string> positional_;
  std::set<std::string> flags_;
  std::map<std::string, std::string> values_;
};

}  // namespace facelab::cli
