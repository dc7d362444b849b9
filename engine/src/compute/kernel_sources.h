// The OpenCL C sources embedded into the engine at build time (cmake/embed_kernels.cmake), with their
// `#include "shared/..."` lines already inlined, so a farm node never reads kernels from disk.
#pragma once

#include <string>
#include <vector>

namespace facelab::compute {

struct KernelSource {
  const char* name;    // file name under kernels/, e.g. "rig.cl"
  const char* source;  // complete OpenCL C text
};

// Defined in the generated file.
const std::vector<KernelSource>& embedded_kernel_sources();

// The source of the embedded kernel file `name`; throws Error(kKernel) naming it (and the embedded files)
// when there is none.
const char* kernel_source(const std::string& name);

}  // namespace facelab::compute
