// bench_rig_eval: the rig kernel on the ICT rig (26,719 vertices × 53 expressions + 50 identity modes)
// against its single-core twin and against the memory bandwidth measured in the same run.
//   bench_rig_eval [--rig rig.json] [--out DIR] [--device SPEC]
// Targets: the kernel at least 1.5× the twin, and within 2× of "bandwidth time" = bytes it must touch /
// the best bandwidth measured here (an OpenCL read kernel and a 2-thread host read over as many bytes).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <random>
#include <stdexcept>
#include <thread>

#include "facelab/compute.h"
#include "facelab/rig.h"
#include "facelab/rig_eval.h"
#include "support/report.h"

namespace facelab::bench {
namespace {

constexpr int kIdentityModes = 50;
constexpr int kWarmup = 5;
constexpr int kRuns = 30;

// Sums a buffer with wide loads, one partial sum per work-item: the device's streaming read rate.
const char* kReadKernel = R"(
__kernel void read_bandwidth(__global const float16* data, int per_item, __global float* sums) {
  const int item = get_global_id(0);
  __global const float16* p = data + (size_t)item * per_item;
  float16 sum = 0.0f;
  for (int i = 0; i < per_item; ++i) sum += p[i];
  sums[item] = sum.s0 + sum.s1 + sum.s2 + sum.s3 + sum.s4 + sum.s5 + sum.s6 + sum.s7 +
               sum.s8 + sum.s9 + sum.sa + sum.sb + sum.sc + sum.sd + sum.se + sum.sf;
}
)";

// A measurement repeated in rounds: every round runs each case once, so that load from other processes
// on this shared machine hits all cases alike and the ratios of medians stay meaningful.
struct Case {
  std::string name;
  std::function<double()> run_ms;  // one run; returns its time in ms
  std::vector<double> samples = {};
};

class DeviceRead {
 public:
  DeviceRead(compute::Context& context, std::size_t bytes, int per_item) : context_(context) {
    items_ = static_cast<int>(bytes / 64 / per_item);
    bytes_ = static_cast<std::size_t>(items_) * per_item * 64;
    std::vector<float> host(bytes_ / sizeof(float), 1.0f);
    cl_int status = CL_SUCCESS;
    data_ = cl::Buffer(context.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, bytes_, host.data(), &status);
    compute::check(status, "allocating the bandwidth buffer");
    sums_ = cl::Buffer(context.context(), CL_MEM_WRITE_ONLY, items_ * sizeof(float), nullptr, &status);
    compute::check(status, "allocating the bandwidth sums");
    kernel_ = cl::Kernel(context.program_from_source("read_bandwidth.cl", kReadKernel), "read_bandwidth", &status);
    compute::check(status, "creating read_bandwidth");
    kernel_.setArg(0, data_);
    kernel_.setArg(1, per_item);
    kernel_.setArg(2, sums_);
  }
  // Kernel time of one read of the buffer, in ms.
  double operator()() {
    cl::Event event;
    compute::check(context_.queue().enqueueNDRangeKernel(kernel_, cl::NullRange, cl::NDRange(items_),
                                                         cl::NullRange, nullptr, &event),
                   "running read_bandwidth");
    event.wait();
    return compute::elapsed_ms(event);
  }
  std::size_t bytes() const { return bytes_; }

 private:
  compute::Context& context_;
  int items_ = 0;
  std::size_t bytes_ = 0;
  cl::Buffer data_, sums_;
  cl::Kernel kernel_;
};

// Two host threads each read half of the buffer (integer sums vectorise without reassociating floats).
class HostRead {
 public:
  explicit HostRead(std::size_t bytes) : data_(bytes / 8, 1) {}
  double operator()() {
    const std::size_t half = data_.size() / 2;
    std::uint64_t sums[2] = {0, 0};
    auto read = [&](int t) {
      std::uint64_t s = 0;
      for (std::size_t i = t * half; i < (t + 1) * half; ++i) s += data_[i];
      sums[t] = s;
    };
    Stopwatch watch;
    std::thread other(read, 1);
    read(0);
    other.join();
    const double ms = watch.elapsed_ms();
    if (sums[0] + sums[1] != half * 2) throw std::runtime_error("host read summed wrongly");
    return ms;
  }

 private:
  std::vector<std::uint64_t> data_;
};

RigCoefficients random_coefficients(const Rig& rig) {
  std::mt19937 random(1);
  std::normal_distribution<float> identity(0.0f, 1.0f);
  std::uniform_real_distribution<float> weight(0.0f, 1.0f);
  RigCoefficients c;
  for (int j = 0; j < rig.expression_count(); ++j) c.expressions.push_back(weight(random));
  for (int k = 0; k < kIdentityModes; ++k) c.identity.push_back(identity(random));
  return c;
}

double max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(double(a[i]) - double(b[i])));
  return worst;
}

// The 1-minute load average before and after: this machine is shared, and the figures mean most when low.
int run(int argc, char** argv) {
  const double load_before = load_average();
  const std::string rig_path = argument(argc, argv, "--rig", "assets/ict-facekit/rig.json");
  RigLoadOptions options;
  options.identity_modes = kIdentityModes;
  const Rig rig = load_rig(rig_path, options);
  compute::Context context(argument(argc, argv, "--device", ""));

  const RigCoefficients coefficients = random_coefficients(rig);
  Pose pose;
  pose.rotation = {0.1, -0.3, 0.05};
  pose.translation = {0.0, 0.0, 60.0};
  const Intrinsics camera = Intrinsics::from_fov_y(30.0, 1920, 1080);

  const int shapes = kIdentityModes + rig.expression_count();
  const std::size_t delta_bytes = std::size_t(shapes) * rig.vertex_count * 3 * sizeof(float);
  // Deltas and neutral read; rig positions, camera positions and pixels written.
  const std::size_t touched = delta_bytes + std::size_t(rig.vertex_count) * (3 + 3 + 3 + 2) * sizeof(float);

  std::vector<Case> cases;
  RigEvaluation twin;
  cases.push_back({"twin", [&] {
                     Stopwatch watch;
                     twin = evaluate_rig_twin(rig, kIdentityModes, coefficients, pose, camera);
                     return watch.elapsed_ms();
                   }});
  // Bandwidth references over as many bytes as the evaluation touches; the fastest one counts.
  std::vector<std::unique_ptr<DeviceRead>> reads;
  for (int per_item : {64, 256}) {
    reads.push_back(std::make_unique<DeviceRead>(context, touched, per_item));
    DeviceRead& read = *reads.back();
    cases.push_back({"device_read_" + std::to_string(per_item * 64 / 1024) + "k",
                     [&read, touched] { return read() * double(touched) / read.bytes(); }});
  }
  HostRead host_read(touched);
  cases.push_back({"host_read_2_threads", [&] { return host_read(); }});

  const RigKernelShape sweep[] = {{0, 0},  {16, 0}, {32, 0}, {64, 0}, {16, 16}, {32, 4},
                                  {32, 8}, {64, 1}, {64, 2}, {64, 4}, {64, 8},  {64, 16}};
  std::vector<std::unique_ptr<RigEvaluator>> evaluators;
  std::vector<std::vector<double>> wall_ms(std::size(sweep));
  for (std::size_t i = 0; i < std::size(sweep); ++i) {
    evaluators.push_back(std::make_unique<RigEvaluator>(context, rig, kIdentityModes, sweep[i]));
    RigEvaluator& evaluator = *evaluators.back();
    std::vector<double>& wall = wall_ms[i];
    cases.push_back({"kernel_" + std::to_string(i), [&evaluator, &wall, &coefficients, &pose, &camera] {
                       Stopwatch watch;
                       evaluator.evaluate(coefficients, pose, camera);
                       wall.push_back(watch.elapsed_ms());
                       return evaluator.last_kernel_ms();
                     }});
  }

  for (int round = 0; round < kWarmup + kRuns; ++round)
    for (Case& c : cases) {
      const double ms = c.run_ms();
      if (round >= kWarmup) c.samples.push_back(ms);
    }
  auto median = [&](const std::string& name) {
    for (const Case& c : cases)
      if (c.name == name) return summarise(c.samples).median_ms;
    throw std::logic_error("no case " + name);
  };

  const double twin_ms = median("twin");
  const double device_read = std::min(median("device_read_4k"), median("device_read_16k"));
  const double host_read_ms = median("host_read_2_threads");
  const double bandwidth_ms = std::min(device_read, host_read_ms);

  Report report("rig_eval");
  report.set("device", context.device().platform + " / " + context.device().name);
  report.set("rig", {{"vertices", rig.vertex_count}, {"expressions", rig.expression_count()},
                     {"identity_modes", kIdentityModes}, {"delta_mb", delta_bytes / 1e6},
                     {"bytes_touched_mb", touched / 1e6}});
  report.set("method", "rounds of one run per case (twin, bandwidth reads, every kernel shape), " +
                           std::to_string(kWarmup) + " warm-up rounds, medians of " + std::to_string(kRuns) +
                           "; kernel_ms from profiling events, wall_ms around evaluate() (coefficient "
                           "upload + enqueue + wait)");
  report.set("load_average_1min", {{"before", load_before}, {"after", load_average()}});
  report.set("twin_ms", twin_ms);
  report.set("bandwidth", {{"device_read_ms", device_read},
                           {"device_read_gb_s", touched / device_read * 1e-6},
                           {"host_2_thread_read_ms", host_read_ms},
                           {"host_2_thread_read_gb_s", touched / host_read_ms * 1e-6},
                           {"bandwidth_time_ms", bandwidth_ms}});

  json::Value chosen;
  for (std::size_t i = 0; i < std::size(sweep); ++i) {
    const RigEvaluator& evaluator = *evaluators[i];
    const RigEvaluation device = evaluator.read();
    const double kernel_ms = median("kernel_" + std::to_string(i));
    std::vector<double> wall(wall_ms[i].begin() + kWarmup, wall_ms[i].end());
    json::Value row = {
        {"case", sweep[i].vertices_per_item == 0 ? "default" : "sweep"},
        {"vertices_per_item", evaluator.shape().vertices_per_item},
        {"work_group", evaluator.shape().work_group_size},
        {"kernel_ms", kernel_ms},
        {"wall_ms", summarise(wall).median_ms},
        {"twin_ms", twin_ms},
        {"speedup_vs_twin", twin_ms / kernel_ms},
        {"kernel_over_bandwidth_time", kernel_ms / bandwidth_ms},
        {"max_diff_cm", std::max(max_abs_diff(device.rig_positions, twin.rig_positions),
                                 max_abs_diff(device.camera_positions, twin.camera_positions))},
        {"max_diff_px", max_abs_diff(device.pixels, twin.pixels)},
        {"runs", kRuns}};
    if (sweep[i].vertices_per_item == 0) chosen = row;
    report.add_row(row);
  }

  const double speedup = chosen["speedup_vs_twin"].get<double>();
  const double over_bandwidth = chosen["kernel_over_bandwidth_time"].get<double>();
  report.set("targets", {{"speedup_vs_twin_at_least", 1.5},
                         {"kernel_over_bandwidth_time_at_most", 2.0},
                         {"speedup_met", speedup >= 1.5},
                         {"bandwidth_met", over_bandwidth <= 2.0},
                         {"measured_on", "the default kernel shape (case \"default\")"}});
  report.print_table({"case", "vertices_per_item", "work_group", "kernel_ms", "wall_ms", "twin_ms",
                      "speedup_vs_twin", "kernel_over_bandwidth_time", "max_diff_cm", "max_diff_px"});
  std::cout << "bandwidth time " << bandwidth_ms << " ms for " << touched / 1e6 << " MB (device read "
            << device_read << " ms, host 2-thread read " << host_read_ms << " ms)\n"
            << "targets: speedup " << speedup << " (>= 1.5: " << (speedup >= 1.5 ? "met" : "not met")
            << "), kernel/bandwidth time " << over_bandwidth << " (<= 2: "
            << (over_bandwidth <= 2.0 ? "met" : "not met") << ")\n";
  report.write(report_dir(argc, argv));
  return 0;
}

}  // namespace
}  // namespace facelab::bench

int main(int argc, char** argv) {
  return facelab::bench::run_main("bench_rig_eval", facelab::bench::run, argc, argv);
}
