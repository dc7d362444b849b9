#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <stdexcept>

namespace facelab::test {
namespace fs = std::filesystem;

namespace {
std::string env_or_throw(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v)
    throw std::runtime_error(std::string(name) + " is not set: run the tests through ctest (or scripts/test.sh)");
  return v;
}
}  // namespace

fs::path ict_rig_path() {
  const fs::path p = env_or_throw("FACELAB_TEST_RIG");
  if (!fs::exists(p))
    throw std::runtime_error("the ICT rig is missing at " + p.string() +
                             ": run scripts/fetch-assets.sh (tests never skip for want of the rig)");
  return p;
}

fs::path shared_path(const std::string& relative) {
  const fs::path p = fs::path(env_or_throw("FACELAB_TEST_SHARED")) / relative;
  if (!fs::exists(p)) throw std::runtime_error("shared asset missing: " + p.string());
  return p;
}

fs::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const char* cache = std::getenv("FACELAB_CACHE");
  const fs::path base = cache && *cache ? fs::path(cache).parent_path() / "test-scratch"
                                        : fs::temp_directory_path() / "facelab-test-scratch";
  fs::path dir = base / (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

Error capture_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no facelab::Error thrown";
  return Error(ErrorKind::kInternal, "no error was thrown");
}

ScopedEnv::ScopedEnv(const char* name, const char* value) : name_(name) {
  if (const char* old = std::getenv(name)) {
    had_value_ = true;
    old_ = old;
  }
  if (value)
    setenv(name, value, 1);
  else
    unsetenv(name);
}

ScopedEnv::~ScopedEnv() {
  if (had_value_)
    setenv(name_.c_str(), old_.c_str(), 1);
  else
    unsetenv(name_.c_str());
}

}  // namespace facelab::test
