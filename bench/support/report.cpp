#include "support/report.h"

#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <numeric>
#include <sstream>
#include <thread>

#include "facelab/file.h"

namespace facelab::bench {

json::Value machine_description() {
  json::Value m;
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) {
      m["cpu"] = line.substr(line.find(':') + 2);
      break;
    }
  }
  m["logical_cores"] = std::thread::hardware_concurrency();
  std::ifstream meminfo("/proc/meminfo");
  for (std::string line; std::getline(meminfo, line);) {
    if (line.rfind("MemTotal", 0) == 0) {
      std::istringstream in(line.substr(9));
      double kb = 0;
      in >> kb;
      m["memory_gib"] = std::round(kb / (1024.0 * 1024.0) * 10) / 10;
      break;
    }
  }
  utsname u{};
  if (uname(&u) == 0) m["os"] = std::string(u.sysname) + " " + u.release + " " + u.machine;
  m["compiler"] = std::string("gcc ") + __VERSION__;
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  m["host"] = host;
  return m;
}

Timing summarise(std::vector<double> samples) {
  Timing t;
  if (samples.empty()) return t;
  std::sort(samples.begin(), samples.end());
  t.runs = static_cast<int>(samples.size());
  t.min_ms = samples.front();
  t.median_ms = samples[samples.size() / 2];
  t.mean_ms = std::accumulate(samples.begin(), samples.end(), 0.0) / samples.size();
  return t;
}

Report::Report(std::string name) : name_(std::move(name)) {
  doc_["format"] = "facelab.bench/1";
  doc_["benchmark"] = name_;
  doc_["facelab"] = FACELAB_VERSION;
  doc_["machine"] = machine_description();
  doc_["rows"] = json::Value::array();
}

void Report::set(const std::string& key, json::Value value) { doc_[key] = std::move(value); }
void Report::add_row(json::Value row) { doc_["rows"].push_back(std::move(row)); }

void Report::print_table(const std::vector<std::string>& columns) const {
  auto cell = [](const json::Value& v) {
    if (v.is_null()) return std::string("-");
    if (v.is_string()) return v.get<std::string>();
    if (v.is_number_float()) {
      std::ostringstream s;
      s << std::setprecision(4) << v.get<double>();
      return s.str();
    }
    return v.dump();
  };
  std::vector<std::size_t> width(columns.size());
  for (std::size_t c = 0; c < columns.size(); ++c) {
    width[c] = columns[c].size();
    for (const auto& row : doc_["rows"])
      width[c] = std::max(width[c], cell(row.value(columns[c], json::Value())).size());
  }
  auto line = [&](auto get) {
    std::ostringstream s;
    for (std::size_t c = 0; c < columns.size(); ++c)
      s << (c ? "  " : "") << std::setw(static_cast<int>(width[c])) << get(c);
    std::cout << s.str() << "\n";
  };
  std::cout << "== " << name_ << " on " << doc_["machine"].value("cpu", "?") << " ("
            << doc_["machine"].value("logical_cores", 0) << " cores)\n";
  line([&](std::size_t c) { return columns[c]; });
  for (const auto& row : doc_["rows"])
    line([&](std::size_t c) { return cell(row.value(columns[c], json::Value())); });
}

void Report::write(const std::filesystem::path& dir) const {
  const auto path = dir / (name_ + ".json");
  write_file_atomic(path, json::dump(doc_));
  std::cout << "report written to " << path.string() << "\n";
}

int run_main(const char* name, int (*run)(int, char**), int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return 1;
  }
}

std::string argument(int argc, char** argv, const std::string& name, const std::string& fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (argv[i] == name) return argv[i + 1];
  return fallback;
}

double load_average() {
  std::ifstream in("/proc/loadavg");
  double load = -1;
  in >> load;
  return load;
}

std::filesystem::path report_dir(int argc, char** argv) { return argument(argc, argv, "--out", "bench/reports"); }

}  // namespace facelab::bench
