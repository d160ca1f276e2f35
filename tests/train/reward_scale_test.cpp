// --reward-scale: parsing TERM=FACTOR lists and scaling the MODEL 6 weights by the term table.
#include "salsa/train/reward_scale.hpp"

#include <doctest/doctest.h>

#include <string>

#include "salsa/rl/reward_terms.hpp"
#include "test_util.hpp"

using namespace salsa;
using salsa::test::error_of;

TEST_CASE("reward scale: the valid names are the table's, in its order") {
  const std::vector<std::string>& names = reward_term_names();
  REQUIRE(names.size() == reward_terms().size());
  for (std::size_t k = 0; k < names.size(); ++k) CHECK(names[k] == reward_terms()[k].name);
  CHECK(names == std::vector<std::string>{"progress", "speed", "heading", "input", "input_change",
                                          "collision", "out_of_bounds", "finish", "timeout",
                                          "perceived_risk"});
}

TEST_CASE("reward scale: items keep their order and every term scales its own weight only") {
  const RewardScale s = parse_reward_scale("timeout=0.5,progress=-2,input=1e-1");
  REQUIRE(s.size() == 3);
  CHECK(s[0] == std::pair<std::string, double>{"timeout", 0.5});
  CHECK(s[1] == std::pair<std::string, double>{"progress", -2.0});
  CHECK(s[2].first == "input");
  CHECK(s[2].second == doctest::Approx(0.1));
  const RewardWeights base;
  for (const RewardTerm& term : reward_terms()) {
    CAPTURE(term.name);
    const RewardWeights w = scale_reward_weights(base, parse_reward_scale(std::string(term.name) + "=3"));
    for (const RewardTerm& other : reward_terms())
      CHECK(w.*other.weight == (&other == &term ? 3.0 * (base.*other.weight) : base.*other.weight));
    CHECK(w.risk_averse == base.risk_averse);
    CHECK(w.target_speed_mps == base.target_speed_mps);
  }
  const RewardWeights w = scale_reward_weights(base, parse_reward_scale("progress=0,speed=2"));
  CHECK(w.progress_per_m == 0.0);
  CHECK(w.speed_deviation == -0.1);
  CHECK(scale_reward_weights(base, {}).heading_deviation == base.heading_deviation);
}

TEST_CASE("reward scale: the error messages name the item and list the valid terms") {
  const auto message = [](const char* text) { return error_of([&] { parse_reward_scale(text); }); };
  CHECK(
      message("speed=1,=2") ==
      "--reward-scale 'speed=1,=2': '=2' is not TERM=FACTOR with a valid term; valid terms: progress, speed, "
      "heading, input, input_change, collision, out_of_bounds, finish, timeout, perceived_risk");
  CHECK(message("progress_per_m=2").find("'progress_per_m=2' is not TERM=FACTOR") != std::string::npos);
  CHECK(message("speed=1,").find("'' is not TERM=FACTOR") != std::string::npos);  // a trailing comma
  CHECK(message("speed=2x") == "--reward-scale 'speed=2x': the factor of 'speed=2x' is not a finite number");
  CHECK(message("speed=").find("the factor of 'speed=' is not a finite number") != std::string::npos);
  CHECK(message("speed=nan").find("not a finite number") != std::string::npos);
  CHECK(message("speed=1,speed=1") == "--reward-scale 'speed=1,speed=1': term 'speed' is given twice");
  CHECK(error_of([] {
          scale_reward_weights(RewardWeights{}, {{"speeed", 2.0}});
        }) ==
        "scale_reward_weights: unknown term 'speeed'; valid: progress, speed, heading, input, input_change, "
        "collision, out_of_bounds, finish, timeout, perceived_risk");
}
