#include "facelab/loss_term.h"

#include <utility>

#include "facelab/error.h"
#include "facelab/plugin/loss.h"
#include "host_callbacks.h"
#include "shared/linearize.h"

namespace facelab {

RobustLoss RobustLoss::parse(const json::Value& value, const std::string& file, const std::string& key) {
  RobustLoss loss;
  if (value.is_null()) return loss;
  const json::Object object(value, file, key);
  object.warn_unknown({"kind", "scale"});
  const std::string kind = object.get_or<std::string>("kind", "none");
  if (kind == "none")
    loss.kind = Kind::kNone;
  else if (kind == "huber")
    loss.kind = Kind::kHuber;
  else if (kind == "cauchy")
    loss.kind = Kind::kCauchy;
  else
    throw object.error("kind", "expected none, huber or cauchy, not '" + kind + "'");
  loss.scale = object.get_or<double>("scale", 1.0);
  if (!(loss.scale > 0)) throw object.error("scale", "must be positive");
  return loss;
}

LossTerm::LossTerm(const PluginHost& host, const std::string& name, const json::Value& config,
                   const std::string& config_file, const std::string& config_key)
    : info_(host.loss_term(name)) {
  const auto& registered = host.registered_losses_.at(name);
  descriptor_ = registered.descriptor;
  const json::Value object = config.is_null() ? json::Value::object() : config;
  const json::Object view(object, config_file, config_key);
  weight_ = view.get_or<double>("weight", 1.0);
  if (!(weight_ >= 0)) throw view.error("weight", "must not be negative");
  level_weights_ = view.get_or<std::vector<double>>("level_weights", {});
  for (double w : level_weights_)
    if (!(w >= 0)) throw view.error("level_weights", "every level's weight must be a number >= 0");
  robust_ = RobustLoss::parse(view.has("robust") ? view.raw("robust") : json::Value(), config_file,
                              view.key_path("robust"));
  const std::string text = object.dump();
  host::clear_error();
  const int status = descriptor_->create(registered.api, text.c_str(), &instance_);
  if (status != FACELAB_OK || !instance_) {
    instance_ = nullptr;
    throw failure("create", status == FACELAB_OK ? FACELAB_ERROR : status);
  }
}

LossTerm::~LossTerm() {
  if (instance_) descriptor_->destroy(instance_);
}

LossTerm::LossTerm(LossTerm&& other) noexcept
    : info_(std::move(other.info_)),
      descriptor_(std::exchange(other.descriptor_, nullptr)),
      instance_(std::exchange(other.instance_, nullptr)),
      weight_(other.weight_),
      level_weights_(std::move(other.level_weights_)),
      robust_(other.robust_) {}

LossTerm& LossTerm::operator=(LossTerm&& other) noexcept {
  if (this != &other) {
    if (instance_) descriptor_->destroy(instance_);
    info_ = std::move(other.info_);
    descriptor_ = std::exchange(other.descriptor_, nullptr);
    instance_ = std::exchange(other.instance_, nullptr);
    weight_ = other.weight_;
    level_weights_ = std::move(other.level_weights_);
    robust_ = other.robust_;
  }
  return *this;
}

Error LossTerm::failure(const char* call, int status) const {
  const std::string text = host::last_error();
  return Error(ErrorKind::kPlugin, "loss term '" + info_.name + "' (" + info_.library.string() + "): " + call +
                                       " failed (" + host::status_text(status) + ")" + (text.empty() ? "" : ": " + text));
}

std::string LossTerm::device_source() const {
  if (!device()) throw Error(ErrorKind::kUsage, "loss term '" + info_.name + "' is a host term");
  host::clear_error();
  const char* source = descriptor_->device_source(instance_);
  if (!source || !*source) throw failure("device_source", FACELAB_ERROR);
  return source;
}

std::vector<float> LossTerm::parameters() const {
  std::vector<float> params(FACELAB_SAMPLE_MAX_PARAMS, 0.0f);
  if (!descriptor_->parameters) return params;
  host::clear_error();
  const int count = descriptor_->parameters(instance_, params.data(), FACELAB_SAMPLE_MAX_PARAMS);
  if (count < 0) throw failure("parameters", count);
  return params;
}

int LossTerm::sample(const facelab_sample& s, const float* params, float* residuals,
                     facelab_sample_derivatives& d) const {
  fl_clear_appended_derivatives(&d);  // left alone by a term that does not shade with the lobe or the key
  return descriptor_->sample(&s, params, residuals, &d);
}

int LossTerm::residual_count(const facelab_problem& problem) const {
  if (device()) throw Error(ErrorKind::kUsage, "loss term '" + info_.name + "' is a device term");
  host::clear_error();
  const int count = descriptor_->residual_count(instance_, &problem);
  if (count < 0) throw failure("residual_count", count);
  return count;
}

void LossTerm::evaluate(const facelab_problem& problem, double* residuals, double* jacobian) const {
  host::clear_error();
  const int status = descriptor_->evaluate(instance_, &problem, residuals, jacobian);
  if (status != FACELAB_OK) throw failure("evaluate", status);
}

}  // namespace facelab
