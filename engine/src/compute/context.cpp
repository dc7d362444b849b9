#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "facelab/compute.h"
#include "facelab/error.h"
#include "facelab/file.h"
#include "facelab/hash.h"
#include "facelab/log.h"
#include "kernel_sources.h"

namespace facelab::compute {
namespace {

bool env_set(const char* name) {
  const char* v = std::getenv(name);
  return v && *v;
}

// No -cl-fast-relaxed-math and no -cl-mad-enable (DESIGN.md §5): kernels round like their twins. Division
// is correctly rounded where the device offers it, since OpenCL otherwise allows 2.5 ulp and the twins'
// division is exact.
std::string standard_options(const cl::Device& device) {
  std::string options = "-cl-std=CL1.2";
  const cl_device_fp_config fp = device.getInfo<CL_DEVICE_SINGLE_FP_CONFIG>();
  if (fp & CL_FP_CORRECTLY_ROUNDED_DIVIDE_SQRT) options += " -cl-fp32-correctly-rounded-divide-sqrt";
  return options;
}

std::string build_log(const cl::Program& program, const cl::Device& device) {
  std::string log;
  program.getBuildInfo(device, CL_PROGRAM_BUILD_LOG, &log);
  return log;
}

// Builds `program`; on failure throws with the whole log, which is what a kernel author needs.
void build(const cl::Program& program, const cl::Device& device, const std::string& name,
           const std::string& options) {
  const cl_int status = program.build(std::vector<cl::Device>{device}, options.c_str());
  if (status == CL_SUCCESS) return;
  throw Error(ErrorKind::kKernel, std::string("build failed (") + error_name(status) + ") with options '" +
                                      options + "'; build log:\n" + build_log(program, device))
      .kernel(name);
}

}  // namespace

Context::Context(const std::string& device_spec) : Context(select_device(device_spec)) {}

Context::Context(DeviceInfo device) : device_(std::move(device)) {
  cl_int status = CL_SUCCESS;
  context_ = cl::Context(device_.device, nullptr, nullptr, nullptr, &status);
  check(status, "creating an OpenCL context on " + device_.name);
  queue_ = cl::CommandQueue(context_, device_.device, CL_QUEUE_PROFILING_ENABLE, &status);
  check(status, "creating a command queue on " + device_.name);
}

const cl::Program& Context::program(const std::string& file, const std::string& options) {
  return program_from_source(file, kernel_source(file), options);
}

const cl::Program& Context::program_from_source(const std::string& name, const std::string& source,
                                                const std::string& options) {
  const std::string all_options =
      standard_options(device_.device) + (options.empty() ? "" : " " + options);
  const std::string key = Hasher().text(name).text(all_options).text(source).hex();
  if (auto it = programs_.find(key); it != programs_.end()) return it->second;

  if (env_set("FACELAB_DUMP_KERNELS"))
    std::cerr << "// ---- FACELAB_DUMP_KERNELS: " << name << " (" << all_options << ")\n" << source << "\n";

  // PoCL keeps its own binary cache under POCL_CACHE_DIR; a second one of ours would only duplicate it.
  const bool disk_cache = !env_set("POCL_CACHE_DIR");
  const std::filesystem::path cached =
      cache_root() / "programs" /
      (Hasher()
           .text(device_.platform)
           .text(device_.name)
           .text(device_.driver_version)
           .text(all_options)
           .text(source)
           .hex() +
       ".bin");

  if (disk_cache && std::filesystem::exists(cached)) {
    const std::vector<std::uint8_t> bytes = read_binary_file(cached);
    cl_int status = CL_SUCCESS;
    std::vector<cl_int> binary_status;
    cl::Program program(context_, std::vector<cl::Device>{device_.device},
                        cl::Program::Binaries{std::vector<unsigned char>(bytes.begin(), bytes.end())},
                        &binary_status, &status);
    if (status == CL_SUCCESS &&
        program.build(std::vector<cl::Device>{device_.device}, all_options.c_str()) == CL_SUCCESS)
      return programs_.emplace(key, std::move(program)).first->second;
    log::warning("ignoring the unusable cached program binary ", cached.string(), " of ", name,
                 " (", error_name(status), "); rebuilding from source");
  }

  cl_int status = CL_SUCCESS;
  cl::Program program(context_, source, false, &status);
  if (status != CL_SUCCESS)
    throw Error(ErrorKind::kKernel, std::string("creating the program failed: ") + error_name(status))
        .kernel(name);
  build(program, device_.device, name, all_options);

  if (disk_cache) {
    std::vector<std::vector<unsigned char>> binaries;
    if (program.getInfo(CL_PROGRAM_BINARIES, &binaries) == CL_SUCCESS && binaries.size() == 1 &&
        !binaries[0].empty()) {
      try {
        write_file_atomic(cached, std::string_view(reinterpret_cast<const char*>(binaries[0].data()),
                                                   binaries[0].size()));
      } catch (const Error& e) {
        log::warning("program cache not written (builds stay correct, only slower): ", e.what());
      }
    }
  }
  return programs_.emplace(key, std::move(program)).first->second;
}

cl::Kernel Context::kernel(const std::string& file, const std::string& kernel_name,
                           const std::string& options) {
  cl_int status = CL_SUCCESS;
  cl::Kernel kernel(program(file, options), kernel_name.c_str(), &status);
  if (status != CL_SUCCESS)
    throw Error(ErrorKind::kKernel, "no kernel '" + kernel_name + "' in the program (" +
                                        error_name(status) + ")")
        .kernel(file);
  return kernel;
}

}  // namespace facelab::compute
