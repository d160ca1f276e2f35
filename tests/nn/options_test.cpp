#include "salsa/nn/options.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>
#include <string>

using namespace salsa;

namespace {

// The is_valid message of `o`, which must be invalid.
std::string error_of(const PolicyOptions& o) {
  std::string error;
  CHECK_FALSE(o.is_valid(&error));
  return error;
}

}  // namespace

TEST_CASE("PolicyOptions defaults are valid and match MODEL 7") {
  PolicyOptions o;
  std::string error;
  CHECK(o.is_valid(&error));
  CHECK(o.is_valid(nullptr));
  CHECK(o.obs_size == 13);
  CHECK(o.hidden_sizes == std::vector<int>{256, 256, 256});
  CHECK(o.action_size == 2);
  CHECK(o.leaky_slope == 0.01);
  o.std_squash = StdSquash::exp_clamped;
  CHECK(o.is_valid(&error));
  o.hidden_sizes.clear();  // a linear policy is allowed
  CHECK(o.is_valid(&error));
}

TEST_CASE("PolicyOptions rules name the field") {
  PolicyOptions o;
  SUBCASE("obs_size") {
    o.obs_size = 0;
    CHECK(error_of(o).find("PolicyOptions::obs_size = 0") == 0);
  }
  SUBCASE("hidden_sizes") {
    o.hidden_sizes = {256, 0, 256};
    CHECK(error_of(o) == "PolicyOptions::hidden_sizes[1] = 0: must be >= 1");
  }
  SUBCASE("hidden layer count and widths at most the shared limits") {
    o.hidden_sizes.assign(kMaxHiddenLayers, 1);
    CHECK(o.is_valid(nullptr));
    o.hidden_sizes.push_back(1);
    CHECK(error_of(o) ==
          "PolicyOptions::hidden_sizes.size() = 65: must be at most 64 layers (kMaxHiddenLayers)");
    o.hidden_sizes = {kMaxLayerWidth, kMaxLayerWidth + 1};
    CHECK(error_of(o) == "PolicyOptions::hidden_sizes[1] = 1048577: must be <= 1048576 (kMaxLayerWidth)");
  }
  SUBCASE("obs_size and action_size at most kMaxLayerWidth") {
    o.obs_size = kMaxLayerWidth + 1;
    CHECK(error_of(o).find("PolicyOptions::obs_size = 1048577: must be <= 1048576") == 0);
    o.obs_size = 13;
    o.action_size = kMaxLayerWidth + 1;
    CHECK(error_of(o).find("PolicyOptions::action_size = 1048577: must be <= 1048576") == 0);
  }
  SUBCASE("init_std at most kMaxInitStd") {
    o.init_std = kMaxInitStd;
    CHECK(o.is_valid(nullptr));
    o.init_std = 1e300;
    CHECK(error_of(o) ==
          "PolicyOptions::init_std = 1e+300: must be <= 100 (kMaxInitStd; actions lie in [-1, 1])");
  }
  SUBCASE("action_size") {
    o.action_size = 0;
    CHECK(error_of(o).find("PolicyOptions::action_size") == 0);
  }
  SUBCASE("leaky_slope below 0") {
    o.leaky_slope = -0.1;
    CHECK(error_of(o).find("PolicyOptions::leaky_slope") == 0);
  }
  SUBCASE("leaky_slope above 1") {
    o.leaky_slope = 1.5;
    CHECK(error_of(o).find("PolicyOptions::leaky_slope = 1.5: must be finite and <= 1") == 0);
  }
  SUBCASE("layer_norm_eps") {
    o.layer_norm_eps = 0.0;
    CHECK(error_of(o).find("PolicyOptions::layer_norm_eps") == 0);
  }
  SUBCASE("init_std positive") {
    o.init_std = -1.0;
    CHECK(error_of(o).find("PolicyOptions::init_std") == 0);
  }
  SUBCASE("min_std (softplus)") {
    o.min_std = -0.1;
    CHECK(error_of(o).find("PolicyOptions::min_std") == 0);
  }
  SUBCASE("init_std above min_std (softplus)") {
    o.min_std = 0.6;
    CHECK(error_of(o).find("PolicyOptions::init_std = 0.55: must be finite and > min_std") == 0);
  }
  SUBCASE("hidden_init_gain") {
    o.hidden_init_gain = 0.0;
    CHECK(error_of(o).find("PolicyOptions::hidden_init_gain") == 0);
  }
  SUBCASE("head_init_gain") {
    o.head_init_gain = -1.0;
    CHECK(error_of(o).find("PolicyOptions::head_init_gain") == 0);
  }
}

TEST_CASE("PolicyOptions exp_clamped rules name the field") {
  PolicyOptions o;
  SUBCASE("log_std_min finite (exp_clamped)") {
    o.std_squash = StdSquash::exp_clamped;
    o.log_std_min = -INFINITY;
    CHECK(error_of(o).find("PolicyOptions::log_std_min") == 0);
  }
  SUBCASE("log_std_max above log_std_min (exp_clamped)") {
    o.std_squash = StdSquash::exp_clamped;
    o.log_std_max = -6.0;
    CHECK(error_of(o).find("PolicyOptions::log_std_max") == 0);
  }
  SUBCASE("init_std inside the clamp (exp_clamped)") {
    o.std_squash = StdSquash::exp_clamped;
    o.init_std = 5.0;
    CHECK(error_of(o).find("PolicyOptions::init_std = 5") == 0);
  }
}

TEST_CASE("softplus-only and exp_clamped-only rules apply only to their squashing") {
  PolicyOptions o;
  o.log_std_max = -10.0;  // ignored with softplus
  CHECK(o.is_valid(nullptr));
  o = PolicyOptions{};
  o.std_squash = StdSquash::exp_clamped;
  o.min_std = 1.0;  // ignored with exp_clamped
  CHECK(o.is_valid(nullptr));
}

TEST_CASE("squashing names round-trip and unknown names list the valid ones") {
  for (MeanSquash s : {MeanSquash::tanh, MeanSquash::linear}) CHECK(parse_mean_squash(to_string(s)) == s);
  for (StdSquash s : {StdSquash::softplus, StdSquash::exp_clamped})
    CHECK(parse_std_squash(to_string(s)) == s);
  CHECK_THROWS_WITH_AS(parse_mean_squash("sigmoid"),
                       "unknown mean squashing 'sigmoid': use one of tanh, linear", std::invalid_argument);
  CHECK_THROWS_WITH_AS(parse_std_squash("exp"),
                       "unknown std squashing 'exp': use one of softplus, exp_clamped",
                       std::invalid_argument);
}
