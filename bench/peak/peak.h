// The machine's limits on an OpenCL device, measured by kernels of the same toolchain as FaceLab's: fp32 FMA
// throughput (independent FMA chains) and streaming memory bandwidth (a read reduction and a copy), so that a
// kernel's figure can be stated as a fraction of what the device reaches in the same run.
#pragma once

#include <string>
#include <vector>

#include "facelab/compute.h"
#include "facelab/json.h"

namespace facelab::bench {

// One variant of the FMA kernel: `chains` independent accumulators per work-item, each of `width` floats.
struct FmaVariant {
  int chains = 16, width = 1;
  std::string name() const;  // "16 chains x float8"
};

struct PeakFigures {
  double fma_gflops = 0;      // median of the best variant's runs
  std::string fma_variant;    // which variant that was
  double read_gbps = 0;       // streaming read (sum of a buffer), bytes read / s
  double copy_gbps = 0;       // copy, bytes read + bytes written / s
  double host_fma_gflops = 0; // one host thread per core, AVX2+FMA chains (0 where the host lacks them)
  json::Value rows;           // every variant's figures, for the report
};

// Runs each kernel `runs` times after a warm-up and returns the medians. `buffer_mib`: the streaming buffer.
PeakFigures measure_peak(compute::Context& context, int runs = 7, int buffer_mib = 256);

}  // namespace facelab::bench
