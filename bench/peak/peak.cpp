#include "peak.h"

#include <immintrin.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "support/report.h"

namespace facelab::bench {
namespace {

// FL_CHAINS accumulators of FL_TYPE per work-item, each x = fma(x, a, b) per iteration: no chain waits on
// another, so the FMA pipes stay full once there are more chains than the latency × pipes. With a < 1 the
// values settle at b / (1 − a) and never overflow; the sum is written so that nothing is optimised away.
constexpr const char* kFmaSource = R"CL(
#define STEP(k) x##k = fma(x##k, a, b);
#if FL_WIDTH == 1
#define FL_TYPE float
#define FL_REDUCE(v) (v)
#elif FL_WIDTH == 4
#define FL_TYPE float4
#define FL_REDUCE(v) (((v).x + (v).y) + ((v).z + (v).w))
#else
#define FL_TYPE float8
#define FL_REDUCE(v) ((((v).s0 + (v).s1) + ((v).s2 + (v).s3)) + (((v).s4 + (v).s5) + ((v).s6 + (v).s7)))
#endif
__kernel void fma_chains(__global float* out, float a_scalar, float b_scalar, int iterations) {
  const FL_TYPE a = (FL_TYPE)(a_scalar), b = (FL_TYPE)(b_scalar);
  const float seed = (float)get_global_id(0) * 1e-7f;
  FL_TYPE x0 = (FL_TYPE)(seed), x1 = x0 + 1.0f, x2 = x0 + 2.0f, x3 = x0 + 3.0f, x4 = x0 + 4.0f, x5 = x0 + 5.0f,
          x6 = x0 + 6.0f, x7 = x0 + 7.0f, x8 = x0 + 8.0f, x9 = x0 + 9.0f, x10 = x0 + 10.0f, x11 = x0 + 11.0f,
          x12 = x0 + 12.0f, x13 = x0 + 13.0f, x14 = x0 + 14.0f, x15 = x0 + 15.0f;
  for (int i = 0; i < iterations; ++i) {
    STEP(0) STEP(1) STEP(2) STEP(3)
#if FL_CHAINS > 4
    STEP(4) STEP(5) STEP(6) STEP(7)
#endif
#if FL_CHAINS > 8
    STEP(8) STEP(9) STEP(10) STEP(11)
#endif
#if FL_CHAINS > 12
    STEP(12) STEP(13) STEP(14) STEP(15)
#endif
  }
  FL_TYPE sum = (x0 + x1) + (x2 + x3);
#if FL_CHAINS > 4
  sum += (x4 + x5) + (x6 + x7);
#endif
#if FL_CHAINS > 8
  sum += (x8 + x9) + (x10 + x11);
#endif
#if FL_CHAINS > 12
  sum += (x12 + x13) + (x14 + x15);
#endif
  out[get_global_id(0)] = FL_REDUCE(sum);
}
)CL";

// Each work-item reads one contiguous block (the CPU device runs a work-item's loop to its end before the next
// work-item, so an interleaved pattern would stride through memory); the copy writes what it reads.
constexpr const char* kStreamSource = R"CL(
__kernel void stream_read(__global const float4* in, int count, __global float* out) {
  const int block = (count + get_global_size(0) - 1) / get_global_size(0);
  const int first = get_global_id(0) * block, end = min(first + block, count);
  float4 sum = (float4)(0.0f);
  for (int i = first; i < end; ++i) sum += in[i];
  out[get_global_id(0)] = (sum.x + sum.y) + (sum.z + sum.w);
}
__kernel void stream_copy(__global const float4* in, __global float4* out) {
  const int i = get_global_id(0);
  out[i] = in[i];
}
)CL";

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

double run_ms(compute::Context& context, cl::Kernel& kernel, std::size_t global, std::size_t local) {
  cl::Event event;
  compute::check(context.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(global),
                                                      local ? cl::NDRange(local) : cl::NullRange, nullptr, &event),
                 "enqueueing a peak kernel");
  compute::check(event.wait(), "running a peak kernel");
  return compute::elapsed_ms(event);
}

// Ten chains of eight floats per thread (Zen/Skylake: FMA latency 4–5 cycles on two pipes), one thread per
// core: what the cores reach without OpenCL, for comparison with the device's figure.
__attribute__((target("avx2,fma"))) double host_fma_chains(long iterations) {
  __m256 a = _mm256_set1_ps(0.999f), b = _mm256_set1_ps(1e-3f);
  __m256 x[10];
  for (int k = 0; k < 10; ++k) x[k] = _mm256_set1_ps(static_cast<float>(k));
  for (long i = 0; i < iterations; ++i)
    for (int k = 0; k < 10; ++k) x[k] = _mm256_fmadd_ps(x[k], a, b);
  float lanes[8];
  __m256 sum = x[0];
  for (int k = 1; k < 10; ++k) sum = _mm256_add_ps(sum, x[k]);
  _mm256_storeu_ps(lanes, sum);
  return lanes[0];
}

double host_fma_gflops(int runs) {
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) return 0;
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  const long iterations = 20'000'000;
  std::vector<double> gflops;
  for (int run = 0; run < runs; ++run) {
    std::vector<std::thread> pool;
    std::vector<double> sink(threads);
    const Stopwatch watch;
    for (unsigned t = 0; t < threads; ++t) pool.emplace_back([&, t] { sink[t] = host_fma_chains(iterations); });
    for (auto& thread : pool) thread.join();
    gflops.push_back(2.0 * 80 * iterations * threads / (watch.elapsed_ms() * 1e6));
  }
  return median(gflops);
}

}  // namespace

std::string FmaVariant::name() const {
  return std::to_string(chains) + " chains x " + (width == 1 ? "float" : "float" + std::to_string(width));
}

PeakFigures measure_peak(compute::Context& context, int runs, int buffer_mib) {
  PeakFigures figures;
  figures.rows = json::Value::array();
  const std::size_t units = std::max(1u, context.device().compute_units);
  // Enough work-items for every compute unit several times over, in work-groups of 64 (the CPU linearisation's).
  const std::size_t global = units * 64 * 8, local = 64;
  cl_int status = CL_SUCCESS;
  cl::Buffer out(context.context(), CL_MEM_WRITE_ONLY, global * sizeof(float), nullptr, &status);
  compute::check(status, "allocating the peak output");

  double best = 0;
  // AVX2 has 16 vector registers: more than 12 chains of float8 spill.
  for (const FmaVariant v : {FmaVariant{8, 1}, FmaVariant{16, 1}, FmaVariant{8, 4}, FmaVariant{16, 4},
                             FmaVariant{4, 8}, FmaVariant{8, 8}, FmaVariant{12, 8}}) {
    const std::string options = "-DFL_CHAINS=" + std::to_string(v.chains) + " -DFL_WIDTH=" + std::to_string(v.width);
    cl::Kernel kernel(context.program_from_source("peak_fma", kFmaSource, options), "fma_chains", &status);
    compute::check(status, "creating kernel fma_chains", "fma_chains");
    // About 2·10⁹ flops a run whatever the variant.
    const int iterations = std::max(16, static_cast<int>(1e9 / (double(global) * v.chains * v.width)));
    kernel.setArg(0, out);
    kernel.setArg(1, 0.999f);
    kernel.setArg(2, 1e-3f);
    kernel.setArg(3, iterations);
    run_ms(context, kernel, global, local);
    std::vector<double> gflops;
    for (int run = 0; run < runs; ++run)
      gflops.push_back(2.0 * global * iterations * v.chains * v.width / (run_ms(context, kernel, global, local) * 1e6));
    const double m = median(gflops);
    figures.rows.push_back({{"kernel", "fma_chains"}, {"variant", v.name()}, {"gflops", m},
                            {"best_gflops", *std::max_element(gflops.begin(), gflops.end())}});
    if (m > best) best = m, figures.fma_variant = v.name();
  }
  figures.fma_gflops = best;

  const int count = buffer_mib * (1 << 20) / 16;  // float4s
  std::vector<float> host(4 * std::size_t(count), 1.0f);
  cl::Buffer in(context.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, host.size() * sizeof(float), host.data(),
                &status);
  compute::check(status, "allocating the streaming buffer");
  cl::Buffer copy(context.context(), CL_MEM_WRITE_ONLY, host.size() * sizeof(float), nullptr, &status);
  compute::check(status, "allocating the copy buffer");
  const double bytes = 16.0 * count;
  {
    cl::Kernel read(context.program_from_source("peak_stream", kStreamSource), "stream_read", &status);
    compute::check(status, "creating kernel stream_read", "stream_read");
    read.setArg(0, in);
    read.setArg(1, count);
    read.setArg(2, out);
    run_ms(context, read, global, local);
    std::vector<double> gbps;
    for (int run = 0; run < runs; ++run) gbps.push_back(bytes / (run_ms(context, read, global, local) * 1e6));
    figures.read_gbps = median(gbps);
    figures.rows.push_back({{"kernel", "stream_read"}, {"buffer_mib", buffer_mib}, {"gbps", figures.read_gbps},
                            {"best_gbps", *std::max_element(gbps.begin(), gbps.end())}});
  }
  {
    cl::Kernel kernel(context.program_from_source("peak_stream", kStreamSource), "stream_copy", &status);
    compute::check(status, "creating kernel stream_copy", "stream_copy");
    kernel.setArg(0, in);
    kernel.setArg(1, copy);
    run_ms(context, kernel, count, local);
    std::vector<double> gbps;
    for (int run = 0; run < runs; ++run) gbps.push_back(2 * bytes / (run_ms(context, kernel, count, local) * 1e6));
    figures.copy_gbps = median(gbps);
    figures.rows.push_back({{"kernel", "stream_copy"}, {"buffer_mib", buffer_mib}, {"gbps", figures.copy_gbps},
                            {"best_gbps", *std::max_element(gbps.begin(), gbps.end())}});
  }
  figures.host_fma_gflops = host_fma_gflops(std::max(3, runs / 2));
  figures.rows.push_back({{"kernel", "host_fma_chains"}, {"variant", "10 chains x __m256, one thread per core"},
                          {"gflops", figures.host_fma_gflops}});
  return figures;
}

}  // namespace facelab::bench
