// Header-only C++ support for the built-in host loss terms (plugin/loss.h, kind FACELAB_LOSS_HOST): config
// parsing, block lookup and the C entry points, so that each term's file holds only its residuals. Nothing here
// crosses the ABI: the C structs do.
#pragma once

#include <cmath>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "facelab/plugin/loss.h"

namespace facelab::losses {

inline const facelab_block* find_block(const facelab_problem& p, uint32_t kind, int32_t frame) {
  for (uint32_t i = 0; i < p.block_count; ++i)
    if (p.blocks[i].kind == kind && p.blocks[i].frame == frame) return &p.blocks[i];
  return nullptr;
}

// The plate frames that have blocks of `kind`, in the problem's (increasing) order.
inline std::vector<int32_t> frames_of(const facelab_problem& p, uint32_t kind = FACELAB_BLOCK_POSE) {
  std::vector<int32_t> frames;
  for (uint32_t i = 0; i < p.block_count; ++i)
    if (p.blocks[i].kind == kind && p.blocks[i].frame >= 0) frames.push_back(p.blocks[i].frame);
  return frames;
}

// Rows the host gives a term: residuals and, when not null, rows of column_count doubles (zero-filled).
struct Rows {
  double* residuals;
  double* jacobian;
  uint32_t columns;
  int next = 0;
  double* row() { return jacobian ? jacobian + std::size_t(next) * columns : nullptr; }
  void put(double r) { residuals[next++] = r; }
};

// A term: T has `explicit T(const nlohmann::json& config)` (throwing std::exception with a message on a bad
// value), `int count(const facelab_problem&) const` and `void evaluate(const facelab_problem&, Rows&) const`.
template <typename T>
struct HostTerm {
  static const facelab_host_api*& host() {
    static const facelab_host_api* h = nullptr;  // set once at registration; read-only afterwards
    return h;
  }
  static void fail(const std::string& message) {
    if (host()) host()->set_error(host()->host, message.c_str());
  }
  static int create(const facelab_host_api*, const char* config_json, void** instance) {
    try {
      const nlohmann::json config = nlohmann::json::parse(config_json ? config_json : "{}");
      *instance = new T(config);
      return FACELAB_OK;
    } catch (const std::exception& e) {
      fail(std::string(T::kName) + ": bad config: " + e.what());
      return FACELAB_BAD_ARGUMENT;
    }
  }
  static void destroy(void* instance) { delete static_cast<T*>(instance); }
  static int residual_count(void* instance, const facelab_problem* problem) {
    try {
      return static_cast<const T*>(instance)->count(*problem);
    } catch (const std::exception& e) {
      fail(std::string(T::kName) + ": " + e.what());
      return FACELAB_ERROR;
    }
  }
  static int evaluate(void* instance, const facelab_problem* problem, double* residuals, double* jacobian) {
    try {
      Rows rows{residuals, jacobian, problem->column_count};
      static_cast<const T*>(instance)->evaluate(*problem, rows);
      return FACELAB_OK;
    } catch (const std::exception& e) {
      fail(std::string(T::kName) + ": " + e.what());
      return FACELAB_ERROR;
    }
  }
  static const facelab_loss_term& descriptor() {
    static const facelab_loss_term term = {sizeof(facelab_loss_term), T::kName, "1.0.0", T::kDescription,
                                           FACELAB_LOSS_HOST, T::kBlocks, T::kConfigKeys, create, destroy,
                                           nullptr, nullptr, nullptr, residual_count, evaluate};
    return term;
  }
  static int register_term(const facelab_host_api* h, facelab_registry* registry) {
    if (h->struct_size < offsetof(facelab_host_api, register_loss_term) + sizeof(h->register_loss_term) ||
        !h->register_loss_term) {
      h->set_error(h->host, "this loss term needs a host of plugin ABI 1.2 or newer (register_loss_term)");
      return FACELAB_ERROR;
    }
    host() = h;
    return h->register_loss_term(registry, &descriptor());
  }
};

inline double number_or(const nlohmann::json& config, const char* key, double fallback) {
  if (!config.contains(key) || config[key].is_null()) return fallback;
  if (!config[key].is_number()) throw std::invalid_argument(std::string("'") + key + "' must be a number");
  const double v = config[key].get<double>();
  if (!(v >= 0)) throw std::invalid_argument(std::string("'") + key + "' must not be negative");
  return v;
}

}  // namespace facelab::losses

#define FACELAB_HOST_LOSS_PLUGIN(T)                                                                         \
  extern "C" FACELAB_PLUGIN_EXPORT uint32_t facelab_plugin_abi_version(void) { return FACELAB_PLUGIN_ABI_VERSION; } \
  extern "C" FACELAB_PLUGIN_EXPORT int facelab_plugin_register(const facelab_host_api* host,                \
                                                               facelab_registry* registry) {               \
    return facelab::losses::HostTerm<T>::register_term(host, registry);                                    \
  }
