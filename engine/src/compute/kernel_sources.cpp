#include "kernel_sources.h"

#include "facelab/compute.h"
#include "facelab/error.h"

namespace facelab::compute {

const char* kernel_source(const std::string& name) {
  std::string known;
  for (const KernelSource& k : embedded_kernel_sources()) {
    if (name == k.name) return k.source;
    known += known.empty() ? k.name : std::string(", ") + k.name;
  }
  throw Error(ErrorKind::kKernel, "no embedded kernel file of that name (embedded: " + known + ")")
      .kernel(name);
}

std::string kernel_source_text(const std::string& file) { return kernel_source(file); }

}  // namespace facelab::compute
