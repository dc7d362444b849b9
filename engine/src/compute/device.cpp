#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "facelab/compute.h"
#include "facelab/error.h"

namespace facelab::compute {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string trimmed(std::string s) {
  // Some drivers pad names with spaces or a trailing NUL.
  while (!s.empty() && (s.back() == '\0' || std::isspace(static_cast<unsigned char>(s.back())))) s.pop_back();
  return s;
}

bool has_extension(const std::string& extensions, const char* name) {
  std::istringstream in(extensions);
  for (std::string e; in >> e;)
    if (e == name) return true;
  return false;
}

std::string uuid_of(const cl::Device& device, const std::string& extensions) {
  if (!has_extension(extensions, "cl_khr_device_uuid")) return "";
  unsigned char uuid[CL_UUID_SIZE_KHR] = {};
  if (clGetDeviceInfo(device(), CL_DEVICE_UUID_KHR, sizeof uuid, uuid, nullptr) != CL_SUCCESS) return "";
  static const char* digits = "0123456789abcdef";
  std::string hex;
  for (unsigned char b : uuid) {
    hex += digits[b >> 4];
    hex += digits[b & 15];
  }
  return hex;
}

std::string no_device_message(const std::string& detail) {
  const char* pocl_cache = std::getenv("POCL_CACHE_DIR");
  const char* home = std::getenv("HOME");
  std::string cache_dir = pocl_cache && *pocl_cache ? std::string("POCL_CACHE_DIR=") + pocl_cache
                          : home && *home ? std::string("POCL_CACHE_DIR is unset, so $HOME/.cache/pocl = ") +
                                                home + "/.cache/pocl"
                                          : std::string("POCL_CACHE_DIR and HOME are both unset");
  return detail +
         ". PoCL reports zero devices when its cache directory (POCL_CACHE_DIR, else $HOME/.cache/pocl) "
         "cannot be created; here " + cache_dir +
         ". Make that folder writable (or point POCL_CACHE_DIR at one) and run with POCL_DEBUG=all to see "
         "why the platform has no device";
}

std::string describe(const DeviceInfo& d) {
  std::ostringstream s;
  s << "  " << d.index << ": " << d.platform << " / " << d.name << " (" << (d.is_gpu ? "GPU" : "CPU")
    << ", " << d.compute_units << " compute units" << (d.uuid.empty() ? "" : ", uuid " + d.uuid) << ")";
  return s.str();
}

bool is_index(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// A UUID may be written with or without the usual dashes.
std::string uuid_digits(const std::string& s) {
  std::string out;
  for (char c : s)
    if (c != '-') out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

std::vector<DeviceInfo> list_devices() {
  std::vector<cl::Platform> platforms;
  const cl_int status = cl::Platform::get(&platforms);
  if (status != CL_SUCCESS || platforms.empty())
    throw Error(ErrorKind::kDevice,
                no_device_message(std::string("no OpenCL platform found (") + error_name(status) + ")"));

  std::vector<DeviceInfo> devices;
  for (const cl::Platform& platform : platforms) {
    std::vector<cl::Device> found;
    if (platform.getDevices(CL_DEVICE_TYPE_ALL, &found) != CL_SUCCESS) continue;  // CL_DEVICE_NOT_FOUND
    for (const cl::Device& device : found) {
      DeviceInfo d;
      d.index = static_cast<int>(devices.size());
      d.platform = trimmed(platform.getInfo<CL_PLATFORM_NAME>());
      d.name = trimmed(device.getInfo<CL_DEVICE_NAME>());
      d.vendor = trimmed(device.getInfo<CL_DEVICE_VENDOR>());
      d.version = trimmed(device.getInfo<CL_DEVICE_VERSION>());
      d.driver_version = trimmed(device.getInfo<CL_DRIVER_VERSION>());
      d.opencl_c_version = trimmed(device.getInfo<CL_DEVICE_OPENCL_C_VERSION>());
      const std::string extensions = device.getInfo<CL_DEVICE_EXTENSIONS>();
      d.uuid = uuid_of(device, extensions);
      d.is_gpu = (device.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_GPU) != 0;
      d.compute_units = device.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
      d.global_memory = device.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
      d.local_memory = device.getInfo<CL_DEVICE_LOCAL_MEM_SIZE>();
      d.max_work_group_size = device.getInfo<CL_DEVICE_MAX_WORK_GROUP_SIZE>();
      d.fp64 = has_extension(extensions, "cl_khr_fp64");
      d.int64_base_atomics = has_extension(extensions, "cl_khr_int64_base_atomics");
      d.int64_extended_atomics = has_extension(extensions, "cl_khr_int64_extended_atomics");
      d.device = device;
      devices.push_back(std::move(d));
    }
  }
  if (devices.empty())
    throw Error(ErrorKind::kDevice,
                no_device_message("the OpenCL platforms (" + std::to_string(platforms.size()) +
                                  ") report no device"));
  return devices;
}

DeviceInfo select_device(const std::string& spec) {
  std::string wanted = spec;
  std::string origin = "device spec";
  if (wanted.empty()) {
    const char* env = std::getenv("FACELAB_DEVICE");
    if (env && *env) {
      wanted = env;
      origin = "FACELAB_DEVICE";
    }
  }
  std::vector<DeviceInfo> devices = list_devices();

  if (wanted.empty()) {
    const DeviceInfo* best = nullptr;
    for (const DeviceInfo& d : devices)
      if (d.is_gpu && (!best || d.compute_units > best->compute_units)) best = &d;
    return best ? *best : devices.front();
  }

  if (is_index(wanted)) {
    const unsigned long index = std::strtoul(wanted.c_str(), nullptr, 10);
    if (index < devices.size()) return devices[index];
  } else {
    const std::string uuid = uuid_digits(wanted);
    for (const DeviceInfo& d : devices)
      if (!d.uuid.empty() && d.uuid == uuid) return d;
    const std::string needle = lower(wanted);
    for (const DeviceInfo& d : devices)
      if (lower(d.platform + " " + d.name).find(needle) != std::string::npos) return d;
  }

  std::string list;
  for (const DeviceInfo& d : devices) list += "\n" + describe(d);
  throw Error(ErrorKind::kUsage, "no OpenCL device matches " + origin + " '" + wanted +
                                     "' (an index, a UUID or a name substring); the devices are:" + list);
}

void check(cl_int status, const std::string& what, const std::string& kernel) {
  if (status == CL_SUCCESS) return;
  Error error(ErrorKind::kDevice, what + " failed: " + error_name(status));
  if (!kernel.empty()) error.kernel(kernel);
  throw error;
}

const char* error_name(cl_int status) {
  switch (status) {
#define FL_CL_ERROR(code) \
  case code:              \
    return #code;
    FL_CL_ERROR(CL_SUCCESS)
    FL_CL_ERROR(CL_DEVICE_NOT_FOUND)
    FL_CL_ERROR(CL_DEVICE_NOT_AVAILABLE)
    FL_CL_ERROR(CL_COMPILER_NOT_AVAILABLE)
    FL_CL_ERROR(CL_MEM_OBJECT_ALLOCATION_FAILURE)
    FL_CL_ERROR(CL_OUT_OF_RESOURCES)
    FL_CL_ERROR(CL_OUT_OF_HOST_MEMORY)
    FL_CL_ERROR(CL_PROFILING_INFO_NOT_AVAILABLE)
    FL_CL_ERROR(CL_MEM_COPY_OVERLAP)
    FL_CL_ERROR(CL_IMAGE_FORMAT_MISMATCH)
    FL_CL_ERROR(CL_IMAGE_FORMAT_NOT_SUPPORTED)
    FL_CL_ERROR(CL_BUILD_PROGRAM_FAILURE)
    FL_CL_ERROR(CL_MAP_FAILURE)
    FL_CL_ERROR(CL_MISALIGNED_SUB_BUFFER_OFFSET)
    FL_CL_ERROR(CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST)
    FL_CL_ERROR(CL_COMPILE_PROGRAM_FAILURE)
    FL_CL_ERROR(CL_LINKER_NOT_AVAILABLE)
    FL_CL_ERROR(CL_LINK_PROGRAM_FAILURE)
    FL_CL_ERROR(CL_DEVICE_PARTITION_FAILED)
    FL_CL_ERROR(CL_KERNEL_ARG_INFO_NOT_AVAILABLE)
    FL_CL_ERROR(CL_INVALID_VALUE)
    FL_CL_ERROR(CL_INVALID_DEVICE_TYPE)
    FL_CL_ERROR(CL_INVALID_PLATFORM)
    FL_CL_ERROR(CL_INVALID_DEVICE)
    FL_CL_ERROR(CL_INVALID_CONTEXT)
    FL_CL_ERROR(CL_INVALID_QUEUE_PROPERTIES)
    FL_CL_ERROR(CL_INVALID_COMMAND_QUEUE)
    FL_CL_ERROR(CL_INVALID_HOST_PTR)
    FL_CL_ERROR(CL_INVALID_MEM_OBJECT)
    FL_CL_ERROR(CL_INVALID_IMAGE_FORMAT_DESCRIPTOR)
    FL_CL_ERROR(CL_INVALID_IMAGE_SIZE)
    FL_CL_ERROR(CL_INVALID_SAMPLER)
    FL_CL_ERROR(CL_INVALID_BINARY)
    FL_CL_ERROR(CL_INVALID_BUILD_OPTIONS)
    FL_CL_ERROR(CL_INVALID_PROGRAM)
    FL_CL_ERROR(CL_INVALID_PROGRAM_EXECUTABLE)
    FL_CL_ERROR(CL_INVALID_KERNEL_NAME)
    FL_CL_ERROR(CL_INVALID_KERNEL_DEFINITION)
    FL_CL_ERROR(CL_INVALID_KERNEL)
    FL_CL_ERROR(CL_INVALID_ARG_INDEX)
    FL_CL_ERROR(CL_INVALID_ARG_VALUE)
    FL_CL_ERROR(CL_INVALID_ARG_SIZE)
    FL_CL_ERROR(CL_INVALID_KERNEL_ARGS)
    FL_CL_ERROR(CL_INVALID_WORK_DIMENSION)
    FL_CL_ERROR(CL_INVALID_WORK_GROUP_SIZE)
    FL_CL_ERROR(CL_INVALID_WORK_ITEM_SIZE)
    FL_CL_ERROR(CL_INVALID_GLOBAL_OFFSET)
    FL_CL_ERROR(CL_INVALID_EVENT_WAIT_LIST)
    FL_CL_ERROR(CL_INVALID_EVENT)
    FL_CL_ERROR(CL_INVALID_OPERATION)
    FL_CL_ERROR(CL_INVALID_GL_OBJECT)
    FL_CL_ERROR(CL_INVALID_BUFFER_SIZE)
    FL_CL_ERROR(CL_INVALID_MIP_LEVEL)
    FL_CL_ERROR(CL_INVALID_GLOBAL_WORK_SIZE)
    FL_CL_ERROR(CL_INVALID_PROPERTY)
    FL_CL_ERROR(CL_INVALID_IMAGE_DESCRIPTOR)
    FL_CL_ERROR(CL_INVALID_COMPILER_OPTIONS)
    FL_CL_ERROR(CL_INVALID_LINKER_OPTIONS)
    FL_CL_ERROR(CL_INVALID_DEVICE_PARTITION_COUNT)
    FL_CL_ERROR(CL_PLATFORM_NOT_FOUND_KHR)
#undef FL_CL_ERROR
    default:
      return "unknown OpenCL error";
  }
}

void reserve(Context& context, cl::Buffer& buffer, std::size_t& capacity, std::size_t bytes, const std::string& what,
             const std::string& kernel) {
  if (bytes <= capacity) return;
  cl_int status = CL_SUCCESS;
  buffer = cl::Buffer(context.context(), CL_MEM_READ_WRITE, bytes, nullptr, &status);
  check(status, "allocating " + what, kernel);
  capacity = bytes;
}

double elapsed_ms(const cl::Event& event) {
  cl_ulong start = 0, end = 0;
  check(event.getProfilingInfo(CL_PROFILING_COMMAND_START, &start), "reading an event's start time");
  check(event.getProfilingInfo(CL_PROFILING_COMMAND_END, &end), "reading an event's end time");
  return static_cast<double>(end - start) * 1e-6;
}

}  // namespace facelab::compute
