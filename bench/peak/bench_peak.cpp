// bench_peak: the limits that FaceLab's kernels are measured against, on the OpenCL device (PoCL on this
// machine's cores): fp32 FMA GFLOP/s from independent FMA chains (several chain counts and vector widths, the
// best kept), streaming memory GB/s (a read reduction and a copy over a 256 MiB buffer), and the same FMA chains
// as a host loop (AVX2, one thread per core) for comparison. Other benchmarks call measure_peak() again in their
// own run, so that their fractions of the limit are taken under the same load.
//   bench_peak [--out DIR] [--device SPEC]
#include <iostream>

#include "facelab/compute.h"
#include "peak.h"
#include "support/report.h"

namespace facelab::bench {
namespace {

int run(int argc, char** argv) {
  compute::Context context(argument(argc, argv, "--device", ""));
  const double load_before = load_average();
  const PeakFigures peak = measure_peak(context);
  Report report("peak");
  report.set("device", context.device().platform + " / " + context.device().name);
  report.set("compute_units", context.device().compute_units);
  report.set("method", "medians of 7 runs after a warm-up, OpenCL profiling events; FMA: 2 flops per fma() of "
                       "independent chains (work-groups of 64, 8 per compute unit); read: bytes read / s; copy: "
                       "bytes read + written / s; host: 10 chains of __m256 per thread, one thread per core, wall "
                       "clock");
  report.set("fma_gflops", peak.fma_gflops);
  report.set("fma_variant", peak.fma_variant);
  report.set("read_gbps", peak.read_gbps);
  report.set("copy_gbps", peak.copy_gbps);
  report.set("host_fma_gflops", peak.host_fma_gflops);
  report.set("device_fma_fraction_of_host", peak.host_fma_gflops > 0 ? peak.fma_gflops / peak.host_fma_gflops : 0.0);
  report.set("load_average_1min", {{"before", load_before}, {"after", load_average()}});
  for (const json::Value& row : peak.rows) report.add_row(row);
  report.print_table({"kernel", "variant", "gflops", "best_gflops", "gbps", "best_gbps"});
  std::cout << "device FMA peak " << peak.fma_gflops << " GFLOP/s (" << peak.fma_variant << "), host "
            << peak.host_fma_gflops << " GFLOP/s; read " << peak.read_gbps << " GB/s, copy " << peak.copy_gbps
            << " GB/s; load average " << load_before << " -> " << load_average() << "\n";
  report.write(report_dir(argc, argv));
  return 0;
}

}  // namespace
}  // namespace facelab::bench

int main(int argc, char** argv) { return facelab::bench::run_main("bench_peak", facelab::bench::run, argc, argv); }
