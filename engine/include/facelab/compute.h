// OpenCL devices, contexts, queues and the program cache (DESIGN.md §9): device discovery and selection,
// programs built from the embedded kernel sources and cached per device, driver, options and source.
#pragma once

#include <algorithm>
#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <CL/opencl.hpp>

namespace facelab::compute {

struct DeviceInfo {
  int index = 0;                 // position in list_devices(): what `--device N` selects
  std::string platform;          // platform name ("Portable Computing Language")
  std::string name;              // device name
  std::string vendor;
  std::string version;           // CL_DEVICE_VERSION
  std::string driver_version;    // CL_DRIVER_VERSION
  std::string opencl_c_version;  // CL_DEVICE_OPENCL_C_VERSION
  std::string uuid;              // cl_khr_device_uuid as 32 hex digits, empty when not reported
  bool is_gpu = false;
  unsigned compute_units = 0;
  std::size_t global_memory = 0, local_memory = 0, max_work_group_size = 0;
  bool fp64 = false;
  bool int64_base_atomics = false, int64_extended_atomics = false;
  cl::Device device;
};

// Every device of every platform. Throws Error(kDevice) when there is none, saying that PoCL reports zero
// devices when its cache directory (POCL_CACHE_DIR, else $HOME/.cache/pocl) cannot be created.
std::vector<DeviceInfo> list_devices();

// `spec`: a device index, a UUID, or a case-insensitive substring of "platform device" names; empty means
// $FACELAB_DEVICE, and when that is unset too, the GPU with the most compute units, else the first CPU.
// Throws Error(kUsage) listing the devices when nothing matches.
DeviceInfo select_device(const std::string& spec = "");

// A device with its context, an in-order profiling queue and built programs.
class Context {
 public:
  explicit Context(const std::string& device_spec = "");
  explicit Context(DeviceInfo device);

  const DeviceInfo& device() const { return device_; }
  const cl::Context& context() const { return context_; }
  const cl::CommandQueue& queue() const { return queue_; }

  // The program built from the embedded kernel file `file` ("rig.cl") with FaceLab's standard options
  // (-cl-std=CL1.2, no fast-math, no mad, correctly rounded division where the device offers it) plus
  // `options`. Built once per context; on disk, binaries are cached under cache_root()/programs keyed on
  // device, driver, options and source (skipped when POCL_CACHE_DIR is set, since PoCL caches itself).
  // A failed build throws Error(kKernel) with .kernel(file) and the full log. FACELAB_DUMP_KERNELS=1 prints
  // each source to stderr before building it.
  const cl::Program& program(const std::string& file, const std::string& options = "");
  // The same for source that is not embedded (a plugin's loss function): `name` labels errors and dumps,
  // and the source itself joins the cache key.
  const cl::Program& program_from_source(const std::string& name, const std::string& source,
                                         const std::string& options = "");
  cl::Kernel kernel(const std::string& file, const std::string& kernel_name,
                    const std::string& options = "");

 private:
  DeviceInfo device_;
  cl::Context context_;
  cl::CommandQueue queue_;
  std::map<std::string, cl::Program> programs_;
};

// The embedded source of kernel file `file` ("linearize.cl"), its includes inlined: for programs the engine
// composes (a loss plugin's per-sample function inserted into the linearisation kernel). Error(kKernel) when
// there is no such file.
std::string kernel_source_text(const std::string& file);

// Throws Error(kDevice) naming `what` and the OpenCL error name (CL_OUT_OF_RESOURCES, ...) when
// `status` is not CL_SUCCESS. Pass the kernel name where one is involved.
void check(cl_int status, const std::string& what, const std::string& kernel = "");
const char* error_name(cl_int status);

// A read-only device buffer holding `values` (one element when empty: OpenCL has no zero-sized buffers), written
// before it returns; errors name `what`.
template <typename T>
cl::Buffer upload(Context& context, const std::vector<T>& values, const std::string& what) {
  cl_int status = CL_SUCCESS;
  const std::size_t bytes = (values.empty() ? 1 : values.size()) * sizeof(T);
  cl::Buffer buffer(context.context(), CL_MEM_READ_ONLY, bytes, nullptr, &status);
  check(status, "allocating " + what);
  if (!values.empty())
    check(context.queue().enqueueWriteBuffer(buffer, CL_TRUE, 0, values.size() * sizeof(T), values.data()),
          "writing " + what);
  return buffer;
}

// A read-write buffer reused across calls: reallocated only when `bytes` exceed `capacity` (its size so far,
// updated here); its contents are undefined after a reallocation. Errors name `what` and `kernel`.
void reserve(Context& context, cl::Buffer& buffer, std::size_t& capacity, std::size_t bytes, const std::string& what,
             const std::string& kernel = "");

// `values` written into such a buffer (grown as reserve() grows it), waiting for the write.
template <typename T>
void write(Context& context, cl::Buffer& buffer, std::size_t& capacity, const std::vector<T>& values,
           const std::string& what, const std::string& kernel = "") {
  reserve(context, buffer, capacity, std::max<std::size_t>(1, values.size()) * sizeof(T), what, kernel);
  if (!values.empty())
    check(context.queue().enqueueWriteBuffer(buffer, CL_TRUE, 0, values.size() * sizeof(T), values.data()),
          "writing " + what, kernel);
}

// Milliseconds between an event's CL_PROFILING_COMMAND_START and _END.
double elapsed_ms(const cl::Event& event);

}  // namespace facelab::compute
