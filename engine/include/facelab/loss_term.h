// One loss-term plugin instance (DESIGN.md §6, §7; plugin/loss.h) with the weight and robust loss the policy
// gives it: what the solver's linearisation calls, device terms through their per-sample source.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "facelab/json.h"
#include "facelab/plugin_host.h"

struct facelab_loss_term;
struct facelab_sample;
struct facelab_sample_derivatives;
struct facelab_problem;

namespace facelab {

// ρ(r) with ρ(r) ≈ r²/2 near 0 (kernels/shared/linearize.h computes it on the device).
struct RobustLoss {
  enum class Kind { kNone = 0, kHuber = 1, kCauchy = 2 };
  Kind kind = Kind::kNone;
  double scale = 1.0;  // Huber's δ or Cauchy's c, in the residual's units
  // {"kind": "none" | "huber" | "cauchy", "scale": s}; errors name `key` (e.g. "solve.terms.photometric.robust").
  static RobustLoss parse(const json::Value& value, const std::string& file, const std::string& key);
};

class LossTerm {
 public:
  // `config`: the term's object in the policy; its `weight` (λ, default 1), `level_weights` and `robust` are read
  // here, the whole object goes to the plugin. Error(kPlugin) with the plugin's text when create fails.
  LossTerm(const PluginHost& host, const std::string& name, const json::Value& config = json::Value::object(),
           const std::string& config_file = {}, const std::string& config_key = {});
  ~LossTerm();
  LossTerm(LossTerm&&) noexcept;
  LossTerm& operator=(LossTerm&&) noexcept;
  LossTerm(const LossTerm&) = delete;
  LossTerm& operator=(const LossTerm&) = delete;

  const LossTermInfo& info() const { return info_; }
  const std::string& name() const { return info_.name; }
  bool device() const { return info_.device; }
  bool touches(std::uint32_t block_kind) const { return (info_.blocks & block_kind) != 0; }
  double weight() const { return weight_; }
  // λ at pyramid level `level` (0 = full size): `level_weights[level]` where the config lists one, else `weight`.
  // A term can then steer the coarse levels, where the image's basin is wide, and leave the finest to the others.
  double weight(int level) const {
    return level >= 0 && level < static_cast<int>(level_weights_.size()) ? level_weights_[level] : weight_;
  }
  const RobustLoss& robust() const { return robust_; }

  // Device terms: the OpenCL C source of <name>_sample, its symbol, the parameters it gets, and the same
  // function compiled for the host.
  std::string device_source() const;
  std::string sample_symbol() const { return info_.name + "_sample"; }
  std::vector<float> parameters() const;
  int sample(const facelab_sample& s, const float* params, float* residuals, facelab_sample_derivatives& d) const;

  // Host terms: the residuals (and rows over problem.column_count columns when `jacobian` is not null).
  int residual_count(const facelab_problem& problem) const;
  void evaluate(const facelab_problem& problem, double* residuals, double* jacobian) const;

 private:
  Error failure(const char* call, int status) const;

  LossTermInfo info_;
  const facelab_loss_term* descriptor_ = nullptr;
  void* instance_ = nullptr;
  double weight_ = 1.0;
  std::vector<double> level_weights_;
  RobustLoss robust_;
};

}  // namespace facelab
