// The reward-term table of MODEL 6: order, names, pointers, and what it drives in rl/.
#include "salsa/rl/reward_terms.hpp"

#include <doctest/doctest.h>

#include <limits>
#include <set>
#include <string>
#include <vector>

#include "test_util.hpp"

using namespace salsa;

namespace {

// The MODEL 6 terms written out by hand, with the fields each one must point at.
struct ExpectedTerm {
  const char* name;
  const char* weight_name;
  bool terminal;
};
const std::vector<ExpectedTerm> kExpected = {{"progress", "progress_per_m", false},
                                             {"speed", "speed_deviation", false},
                                             {"heading", "heading_deviation", false},
                                             {"input", "input_magnitude", false},
                                             {"input_change", "input_change", false},
                                             {"collision", "collision", true},
                                             {"out_of_bounds", "out_of_bounds", true},
                                             {"finish", "finish", true},
                                             {"timeout", "timeout", true},
                                             {"perceived_risk", "perceived_risk", false}};

// The address of the RewardWeights field named `field`, spelled out by hand.
const double* weight_field(const RewardWeights& w, const std::string& field) {
  if (field == "progress_per_m") return &w.progress_per_m;
  if (field == "speed_deviation") return &w.speed_deviation;
  if (field == "heading_deviation") return &w.heading_deviation;
  if (field == "input_magnitude") return &w.input_magnitude;
  if (field == "input_change") return &w.input_change;
  if (field == "collision") return &w.collision;
  if (field == "out_of_bounds") return &w.out_of_bounds;
  if (field == "finish") return &w.finish;
  if (field == "timeout") return &w.timeout;
  if (field == "perceived_risk") return &w.perceived_risk;
  return nullptr;
}

// The address of the RewardTotals slot of term `name`, spelled out by hand.
const double* total_slot(const RewardTotals& t, const std::string& name) {
  if (name == "progress") return &t.progress;
  if (name == "speed") return &t.speed;
  if (name == "heading") return &t.heading;
  if (name == "input") return &t.input;
  if (name == "input_change") return &t.input_change;
  if (name == "collision") return &t.collision;
  if (name == "out_of_bounds") return &t.out_of_bounds;
  if (name == "finish") return &t.finish;
  if (name == "timeout") return &t.timeout;
  if (name == "perceived_risk") return &t.perceived_risk;
  return nullptr;
}

// Totals with a distinct, exactly representable value per term (k + 1 quarters).
RewardTotals numbered_totals(double sign) {
  RewardTotals t;
  t.progress = sign * 0.25;
  t.speed = sign * 0.5;
  t.heading = sign * 0.75;
  t.input = sign * 1.0;
  t.input_change = sign * 1.25;
  t.collision = sign * 1.5;
  t.out_of_bounds = sign * 1.75;
  t.finish = sign * 2.0;
  t.timeout = sign * 2.25;
  t.perceived_risk = sign * 2.5;
  return t;
}

}  // namespace

TEST_CASE("reward terms: the table lists MODEL 6's ten terms in order, terminal ones marked") {
  const auto& terms = reward_terms();
  REQUIRE(terms.size() == kExpected.size());
  CHECK(kRewardTermCount == 10);
  for (std::size_t k = 0; k < terms.size(); ++k) {
    CAPTURE(k);
    CHECK(terms[k].name == kExpected[k].name);
    CHECK(terms[k].weight_name == kExpected[k].weight_name);
    CHECK(terms[k].terminal == kExpected[k].terminal);
  }
  CHECK(reward_term_list() ==
        "progress, speed, heading, input, input_change, collision, out_of_bounds, finish, timeout, "
        "perceived_risk");
}

TEST_CASE("reward terms: each term's weight pointer and total pointer are its own") {
  const RewardWeights w;
  const RewardTotals t;
  std::set<const double*> weights, totals;
  for (const RewardTerm& term : reward_terms()) {
    CAPTURE(term.name);
    CHECK(&(w.*term.weight) == weight_field(w, std::string(term.weight_name)));
    CHECK(&(t.*term.total) == total_slot(t, std::string(term.name)));
    weights.insert(&(w.*term.weight));
    totals.insert(&(t.*term.total));
  }
  CHECK(weights.size() == kRewardTermCount);  // no two terms share a weight
  CHECK(totals.size() == kRewardTermCount);   // or a slot
  CHECK(w.*reward_term("collision").weight == -50.0);
  CHECK(w.*reward_term("finish").weight == 20.0);
  CHECK(w.*reward_term("perceived_risk").weight == -0.1);
}

TEST_CASE("reward terms: lookup by name, and an unknown name lists the valid ones") {
  CHECK(find_reward_term("timeout") == &reward_terms()[8]);
  CHECK(find_reward_term("progress_per_m") == nullptr);  // a weight field is not a term name
  CHECK(find_reward_term("") == nullptr);
  CHECK(&reward_term("input_change") == &reward_terms()[4]);
  CHECK(test::error_of([] { reward_term("colision"); }) ==
        "'colision' is not a reward term; valid: progress, speed, heading, input, input_change, "
        "collision, out_of_bounds, finish, timeout, perceived_risk");
}

TEST_CASE("reward totals: total, += and /= act on every term, as hand sums") {
  const RewardTotals a = numbered_totals(1.0);
  CHECK(a.total() == 0.25 + 0.5 + 0.75 + 1.0 + 1.25 + 1.5 + 1.75 + 2.0 + 2.25 + 2.5);
  CHECK(RewardTotals{}.total() == 0.0);
  RewardTotals sum = a;
  sum += numbered_totals(3.0);
  CHECK(sum.progress == 1.0);
  CHECK(sum.speed == 2.0);
  CHECK(sum.heading == 3.0);
  CHECK(sum.input == 4.0);
  CHECK(sum.input_change == 5.0);
  CHECK(sum.collision == 6.0);
  CHECK(sum.out_of_bounds == 7.0);
  CHECK(sum.finish == 8.0);
  CHECK(sum.timeout == 9.0);
  CHECK(sum.perceived_risk == 10.0);
  CHECK(sum.total() == 55.0);
  sum /= 4.0;
  for (const RewardTerm& term : reward_terms()) CHECK(sum.*term.total == a.*term.total);
  RewardTotals one;
  one.perceived_risk = -0.5;
  CHECK(one.total() == -0.5);  // the last term counts too
}

TEST_CASE("RewardWeights::is_valid: a finite rule per term, with the messages of the field names") {
  const std::vector<std::string> expected = {"RewardWeights::progress_per_m = inf: must be finite",
                                             "RewardWeights::speed_deviation = inf: must be finite",
                                             "RewardWeights::heading_deviation = inf: must be finite",
                                             "RewardWeights::input_magnitude = inf: must be finite",
                                             "RewardWeights::input_change = inf: must be finite",
                                             "RewardWeights::collision = inf: must be finite",
                                             "RewardWeights::out_of_bounds = inf: must be finite",
                                             "RewardWeights::finish = inf: must be finite",
                                             "RewardWeights::timeout = inf: must be finite",
                                             "RewardWeights::perceived_risk = inf: must be finite"};
  std::string error;
  CHECK(RewardWeights{}.is_valid(&error));
  for (std::size_t k = 0; k < reward_terms().size(); ++k) {
    RewardWeights w;
    w.*reward_terms()[k].weight = std::numeric_limits<double>::infinity();
    CHECK_FALSE(w.is_valid(&error));
    CHECK(error == expected[k]);
    CHECK_FALSE(w.is_valid(nullptr));
  }
  RewardWeights w;
  w.speed_deviation = std::numeric_limits<double>::quiet_NaN();
  w.timeout = std::numeric_limits<double>::infinity();
  CHECK_FALSE(w.is_valid(&error));
  CHECK(error == "RewardWeights::speed_deviation = nan: must be finite");  // the first broken rule
  w = RewardWeights{};
  w.target_speed_mps = -1.0;
  CHECK_FALSE(w.is_valid(&error));
  CHECK(error == "RewardWeights::target_speed_mps = -1: must be finite and >= 0.0");
}
