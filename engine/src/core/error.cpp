#include "facelab/error.h"

namespace facelab {

const char* to_string(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kIo: return "io";
    case ErrorKind::kParse: return "parse";
    case ErrorKind::kFormat: return "format";
    case ErrorKind::kValidation: return "validation";
    case ErrorKind::kDevice: return "device";
    case ErrorKind::kKernel: return "kernel";
    case ErrorKind::kPlugin: return "plugin";
    case ErrorKind::kUsage: return "usage";
    case ErrorKind::kInternal: return "internal";
  }
  return "unknown";
}

Error::Error(ErrorKind kind, std::string message)
    : std::runtime_error(message), kind_(kind), message_(std::move(message)) {
  compose();
}

Error& Error::file(std::string path) & { file_ = std::move(path); compose(); return *this; }
Error&& Error::file(std::string path) && { return std::move(this->file(std::move(path))); }
Error& Error::key(std::string key) & { key_ = std::move(key); compose(); return *this; }
Error&& Error::key(std::string key) && { return std::move(this->key(std::move(key))); }
Error& Error::frame(int frame) & { frame_ = frame; compose(); return *this; }
Error&& Error::frame(int frame) && { return std::move(this->frame(frame)); }
Error& Error::kernel(std::string kernel) & { kernel_ = std::move(kernel); compose(); return *this; }
Error&& Error::kernel(std::string kernel) && { return std::move(this->kernel(std::move(kernel))); }

void Error::compose() {
  what_.clear();
  if (!file_.empty()) what_ += file_ + ": ";
  if (!key_.empty()) what_ += key_ + ": ";
  if (frame_) what_ += "frame " + std::to_string(*frame_) + ": ";
  if (!kernel_.empty()) what_ += "kernel " + kernel_ + ": ";
  what_ += message_;
}

}  // namespace facelab
