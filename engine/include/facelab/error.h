// facelab::Error: the one exception type of the engine. It carries a kind and the file, key, frame or
// kernel involved, so that a farm log line says what failed and where without a debugger.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

namespace facelab {

enum class ErrorKind {
  kIo,          // a file could not be opened, read or written
  kParse,       // a file is not valid in its syntax (JSON, OBJ, ...)
  kFormat,      // a file parses but breaks its format: missing key, wrong type, bad value
  kValidation,  // inputs are individually fine but inconsistent (vertex counts, ranges, names)
  kDevice,      // no usable OpenCL platform/device, or a device call failed
  kKernel,      // an OpenCL program failed to build or a kernel failed to run
  kPlugin,      // a plugin could not be loaded, was refused, or returned an error
  kUsage,       // a command-line or API misuse
  kInternal,    // a broken invariant inside FaceLab: a bug
};

const char* to_string(ErrorKind kind);

// Built fluently where thrown:
//   throw Error(ErrorKind::kFormat, "expected a number").file(path).key("camera.fov_y_deg");
// what() is "<file>: <key>: frame <n>: kernel <k>: <message>" with the parts that were given.
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, std::string message);

  Error& file(std::string path) &;
  Error&& file(std::string path) &&;
  Error& key(std::string key) &;
  Error&& key(std::string key) &&;
  Error& frame(int frame) &;
  Error&& frame(int frame) &&;
  Error& kernel(std::string kernel) &;
  Error&& kernel(std::string kernel) &&;

  ErrorKind kind() const { return kind_; }
  const std::string& message() const { return message_; }
  const std::string& file_path() const { return file_; }
  const std::string& key_name() const { return key_; }
  std::optional<int> frame_number() const { return frame_; }
  const std::string& kernel_name() const { return kernel_; }

  const char* what() const noexcept override { return what_.c_str(); }

 private:
  void compose();

  ErrorKind kind_;
  std::string message_;
  std::string file_;
  std::string key_;
  std::optional<int> frame_;
  std::string kernel_;
  std::string what_;
};

}  // namespace facelab
