// What every test needs from its environment: the rig and shared/ paths (failing loudly when absent) and a
// fresh scratch folder per test.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "facelab/error.h"

namespace facelab::test {

// FACELAB_TEST_RIG: the unpacked ICT rig's rig.json. Fails the test (GTEST_FAIL via exception) when the
// variable is unset or the file is missing, naming scripts/fetch-assets.sh.
std::filesystem::path ict_rig_path();

// FACELAB_TEST_SHARED joined with `relative`; fails when the file is missing.
std::filesystem::path shared_path(const std::string& relative);

// A new empty folder under the build tree's test scratch area, unique to the running test.
std::filesystem::path scratch_dir();

// Runs `f` and returns the facelab::Error it throws; records a test failure when it throws none.
Error capture_error(const std::function<void()>& f);

// Sets (or, with value nullptr, unsets) an environment variable for one scope and restores it after.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value);
  ~ScopedEnv();
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string name_;
  bool had_value_ = false;
  std::string old_;
};

}  // namespace facelab::test
