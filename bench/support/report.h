// A benchmark's output: a table on stdout and a JSON report (facelab.bench/1) naming the machine, so
// that figures in bench/reports/ can be compared only where they were measured on the same hardware.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "facelab/json.h"

namespace facelab::bench {

// CPU model, core count, memory, OS and compiler, read from /proc and the build.
json::Value machine_description();

// Wall-clock statistics of repeated runs.
struct Timing {
  double median_ms = 0, min_ms = 0, mean_ms = 0;
  int runs = 0;
};
Timing summarise(std::vector<double> samples_ms);

class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double elapsed_ms() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

// Collects rows of named values and writes them both as an aligned table and as JSON.
class Report {
 public:
  explicit Report(std::string name);  // e.g. "rig_eval"
  void set(const std::string& key, json::Value value);  // top-level fields (targets, verdicts, notes)
  void add_row(json::Value row);                          // one object per measured case
  void print_table(const std::vector<std::string>& columns) const;
  // Writes <dir>/<name>.json atomically and says where on stdout.
  void write(const std::filesystem::path& dir) const;

 private:
  std::string name_;
  json::Value doc_;
};

// A benchmark's main: runs `run` and turns an exception into a message and exit code 1.
int run_main(const char* name, int (*run)(int, char**), int argc, char** argv);

// The value after `name` ("--rig") in argv, else `fallback`.
std::string argument(int argc, char** argv, const std::string& name, const std::string& fallback);

// The 1-minute load average (/proc/loadavg), recorded in reports: figures from a busy machine read differently.
double load_average();

// The report folder: argv "--out DIR" if given, else "bench/reports" relative to the current folder.
std::filesystem::path report_dir(int argc, char** argv);

}  // namespace facelab::bench
