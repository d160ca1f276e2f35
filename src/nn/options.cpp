#include "salsa/nn/options.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "salsa/core/validate.hpp"

namespace salsa {

std::string_view to_string(MeanSquash s) {
  switch (s) {
    case MeanSquash::tanh: return "tanh";
    case MeanSquash::linear: return "linear";
  }
  return "unknown";
}

std::string_view to_string(StdSquash s) {
  switch (s) {
    case StdSquash::softplus: return "softplus";
    case StdSquash::exp_clamped: return "exp_clamped";
  }
  return "unknown";
}

MeanSquash parse_mean_squash(std::string_view name) {
  if (name == "tanh") return MeanSquash::tanh;
  if (name == "linear") return MeanSquash::linear;
  throw std::invalid_argument("unknown mean squashing '" + std::string(name) + "': use one of tanh, linear");
}

StdSquash parse_std_squash(std::string_view name) {
  if (name == "softplus") return StdSquash::softplus;
  if (name == "exp_clamped") return StdSquash::exp_clamped;
  throw std::invalid_argument("unknown std squashing '" + std::string(name) +
                              "': use one of softplus, exp_clamped");
}

bool PolicyOptions::is_valid(std::string* error) const {
  const std::string width_rule = "<= " + std::to_string(kMaxLayerWidth) + " (kMaxLayerWidth)";
  SALSA_OPTION_GE(PolicyOptions, obs_size, 1);
  if (obs_size > kMaxLayerWidth)
    return detail::option_fails(error, "PolicyOptions::obs_size", obs_size, width_rule.c_str());
  if (hidden_sizes.size() > static_cast<std::size_t>(kMaxHiddenLayers)) {
    const std::string rule = "at most " + std::to_string(kMaxHiddenLayers) + " layers (kMaxHiddenLayers)";
    return detail::option_fails(error, "PolicyOptions::hidden_sizes.size()", hidden_sizes.size(),
                                rule.c_str());
  }
  for (std::size_t i = 0; i < hidden_sizes.size(); ++i) {
    const std::string name = "PolicyOptions::hidden_sizes[" + std::to_string(i) + "]";
    if (hidden_sizes[i] < 1) return detail::option_fails(error, name.c_str(), hidden_sizes[i], ">= 1");
    if (hidden_sizes[i] > kMaxLayerWidth)
      return detail::option_fails(error, name.c_str(), hidden_sizes[i], width_rule.c_str());
  }
  SALSA_OPTION_GE(PolicyOptions, action_size, 1);
  if (action_size > kMaxLayerWidth)
    return detail::option_fails(error, "PolicyOptions::action_size", action_size, width_rule.c_str());
  SALSA_OPTION_GE(PolicyOptions, leaky_slope, 0.0);
  SALSA_OPTION_LE(PolicyOptions, leaky_slope, 1.0);
  SALSA_OPTION_GT(PolicyOptions, layer_norm_eps, 0.0);
  SALSA_OPTION_GT(PolicyOptions, init_std, 0.0);
  if (!(init_std <= kMaxInitStd))
    return detail::option_fails(error, "PolicyOptions::init_std", init_std,
                                "<= 100 (kMaxInitStd; actions lie in [-1, 1])");
  if (std_squash == StdSquash::softplus) {
    SALSA_OPTION_GE(PolicyOptions, min_std, 0.0);
    SALSA_OPTION_GT(PolicyOptions, init_std, min_std);
  } else {
    SALSA_OPTION_FINITE(PolicyOptions, log_std_min);
    SALSA_OPTION_GT(PolicyOptions, log_std_max, log_std_min);
    const double log_init_std = std::log(init_std);
    if (!(log_init_std > log_std_min && log_init_std < log_std_max)) {
      return detail::option_fails(error, "PolicyOptions::init_std", init_std,
                                  "inside (exp(log_std_min), exp(log_std_max)) for exp_clamped");
    }
  }
  SALSA_OPTION_GT(PolicyOptions, hidden_init_gain, 0.0);
  SALSA_OPTION_GE(PolicyOptions, head_init_gain, 0.0);
  return true;
}

}  // namespace salsa
