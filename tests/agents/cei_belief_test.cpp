// Perception, belief and collision probability of the CEI pedestrian (MODEL 3.1-3.3),
// by hand-worked values and properties; the golden cases are in cei_golden_test.cpp.
#include "salsa/agents/cei_belief.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <vector>

#include "golden.hpp"

using namespace salsa;

namespace {

constexpr double kPi = 3.14159265358979323846;

// The hand-worked configuration A of MODEL 3.2: ego at (0.25, 2) walking +y (d = +1),
// the other at (-0.25, 6) walking -y at 1.2 m/s with 0.12 m/s to its own left.
struct ConfigA {
  CeiParams params;
  double width = 2.5, ego_x = 0.25, ego_y = 2.0;
  Observation o;
  ConfigA() {
    params.cultural_bias = 1.2;
    o.x = -0.25;
    o.y = 6.0;
    o.v_lon = 1.2;
    o.v_lat = 0.12;
    o.heading = -kPi / 2;
  }
};

// p_left of an ego at the origin walking +y for an observation at (x, y) with lateral velocity v_lat.
double p_left_at(double x, double y, double v_lat) {
  CeiParams p;
  Observation o;
  o.x = x;
  o.y = y;
  o.v_lat = v_lat;
  o.heading = -kPi / 2;
  std::vector<BeliefPoint> belief;
  update_belief(p, 2.5, 0.0, 0.0, o, belief);
  return belief[0].weight[0] / (p.ego_effect_weight * (2.0 - p.cultural_bias));
}

// A belief point with one component of weight 1 (the others weigh nothing).
BeliefPoint single_component(double mu, double sd, double y) {
  BeliefPoint b;
  b.mu[0] = mu;
  b.sigma[0] = sd;
  b.weight[0] = 1.0;
  b.y = y;
  return b;
}

}  // namespace

TEST_CASE("initial_observation: own velocities and minus own heading (MODEL 3.1)") {
  const Observation o = initial_observation(1.3, -0.2, kPi / 2);
  CHECK(o.v_lon == 1.3);
  CHECK(o.v_lat == -0.2);
  CHECK(o.heading == -kPi / 2);
  CHECK(o.x == 0.0);
  CHECK(o.y == 0.0);
}

TEST_CASE("update_perception: the first-order filter by hand, position taken as is (noise off)") {
  CeiParams p;
  p.perception_noise = false;
  Observation o = initial_observation(1.3, 0.0, kPi / 2);
  Body other;
  other.x = 0.4;
  other.y = 14.0;
  other.v_lon = 1.0;
  other.v_lat = 0.5;
  other.heading = -1.5;
  std::mt19937_64 rng(7);
  const std::mt19937_64 before = rng;
  update_perception(p, 0.05, other, o, rng);
  CHECK(o.x == 0.4);
  CHECK(o.y == 14.0);
  CHECK(o.v_lon == doctest::Approx(1.3 + 0.1 * (1.0 - 1.3)).epsilon(1e-15));  // 1.27
  CHECK(o.v_lat == doctest::Approx(0.05).epsilon(1e-15));                     // 0 + 0.1 * 0.5
  CHECK(o.heading == doctest::Approx(-kPi / 2 + 0.1 * (-1.5 + kPi / 2)).epsilon(1e-15));
  CHECK(rng == before);  // the switch off draws nothing
  // A second step filters from the first one's output.
  update_perception(p, 0.05, other, o, rng);
  CHECK(o.v_lon == doctest::Approx(1.27 + 0.1 * (1.0 - 1.27)).epsilon(1e-15));
  CHECK(o.v_lat == doctest::Approx(0.05 + 0.1 * 0.45).epsilon(1e-15));
}

TEST_CASE("update_perception: v_lon is clamped at 0 after its update, v_lat and heading are not") {
  CeiParams p;
  p.perception_noise = false;
  Observation o;
  o.v_lon = 0.1;
  o.v_lat = 0.0;
  o.heading = 0.0;
  Body other;
  other.v_lon = -2.0;  // 0.1 + 0.1 (-2 - 0.1) = -0.11 -> 0
  other.v_lat = -2.0;  // 0 + 0.1 (-2) = -0.2, kept
  other.heading = -1.0;
  std::mt19937_64 rng(1);
  update_perception(p, 0.05, other, o, rng);
  CHECK(o.v_lon == 0.0);
  CHECK(o.v_lat == doctest::Approx(-0.2).epsilon(1e-15));
  CHECK(o.heading == doctest::Approx(-0.1).epsilon(1e-15));
  // The clamp acts on the updated value, not on the true velocity: from 1.0 the
  // filter still gives 1.0 + 0.1 (-2 - 1) = 0.7.
  o.v_lon = 1.0;
  update_perception(p, 0.05, other, o, rng);
  CHECK(o.v_lon == doctest::Approx(0.7).epsilon(1e-15));
}

TEST_CASE("update_perception: noise N(0, (0.03 sqrt(dt))^2) drawn lon, lat, heading in that order") {
  CeiParams quiet;
  quiet.perception_noise = false;
  CeiParams noisy;
  Body other;
  other.x = 0.1;
  other.y = 10.0;
  other.v_lon = 1.3;
  other.v_lat = 0.1;
  other.heading = -kPi / 2;
  const Observation start = initial_observation(1.3, 0.0, kPi / 2);
  std::mt19937_64 rng(2024);
  std::mt19937_64 replay = rng;
  Observation clean = start, o = start;
  update_perception(quiet, 0.05, other, clean, rng);
  update_perception(noisy, 0.05, other, o, rng);
  // The replay draws the noise with MODEL 3.1's sd, 0.03 sqrt(0.05) ~ 0.0067.
  std::normal_distribution<double> normal(0.0, 0.03 * std::sqrt(0.05));
  const double n_lon = normal(replay), n_lat = normal(replay), n_heading = normal(replay);
  CHECK(o.v_lon == doctest::Approx(clean.v_lon + n_lon).epsilon(1e-14));
  CHECK(o.v_lat == doctest::Approx(clean.v_lat + n_lat).epsilon(1e-14));
  CHECK(o.heading == doctest::Approx(clean.heading + n_heading).epsilon(1e-14));
  CHECK(o.x == clean.x);  // positions carry no noise
  CHECK(o.y == clean.y);
  CHECK(rng == replay);  // exactly the three draws
}

TEST_CASE("update_perception: the noise sd scales with sqrt(dt)") {
  CeiParams p;
  p.perception_gain = 1.0;  // the output is the truth plus the noise of this step
  Body other;
  other.v_lon = 5.0;  // far from the clamp
  std::mt19937_64 rng(99);
  const int n = 20000;
  for (const double dt : {0.05, 0.2}) {
    double sum2 = 0.0;
    for (int i = 0; i < n; ++i) {
      Observation o;
      update_perception(p, dt, other, o, rng);
      sum2 += (o.v_lat - 0.0) * (o.v_lat - 0.0);
    }
    // Standard error of the sd estimate: sd / sqrt(2n) ~ 0.5 %; allow 3 %.
    CHECK(std::sqrt(sum2 / n) == doctest::Approx(0.03 * std::sqrt(dt)).epsilon(0.03));
  }
}

TEST_CASE("update_belief: p_left, means, sds and weights of configuration A by hand (MODEL 3.2)") {
  const ConfigA a;
  std::vector<BeliefPoint> belief;
  update_belief(a.params, a.width, a.ego_x, a.ego_y, a.o, belief);
  REQUIRE(belief.size() == 28);
  // p_left = (atan2((6 - 2)/4, -0.25 - 0.25) - pi/2)/pi + 0.5 - 0.12 = atan(0.5)/pi + 0.38.
  const double p_left = std::atan(0.5) / kPi + 0.38;
  CHECK(p_left == doctest::Approx(0.5275836176504333).epsilon(1e-15));
  // Weights: 0.5 (2 - 1.2) p_left, 0.5 * 1.2 p_right, 0.5.
  // sds: x_left = -1.25, |x_left - x| = 1.5: (1.5 - 0.3)/6 = 0.2 and (2.5 - 1.5 - 0.3)/6 = 0.7/6.
  for (int k = 0; k < 28; ++k) {
    const BeliefPoint& b = belief[k];
    const double t = (k + 1) / 4.0;
    INFO("k = " << k << ", t_k = " << t);
    CHECK(b.weight[0] == doctest::Approx(0.21103344706017332).epsilon(1e-14));
    CHECK(b.weight[1] == doctest::Approx(0.28344982940974).epsilon(1e-14));
    CHECK(b.weight[2] == 0.5);
    CHECK(b.sigma[0] == doctest::Approx(0.2).epsilon(1e-14));
    CHECK(b.sigma[1] == doctest::Approx(0.7 / 6.0).epsilon(1e-14));
    CHECK(b.sigma[2] == doctest::Approx(t * t / 30.0).epsilon(1e-14));  // 0.5 t^2 (0.2 / 3)
    // Heading -pi/2: y_k = 6 - 1.2 t (no lateral-velocity term), xe_k = -0.25 + 0.12 t.
    CHECK(b.y == doctest::Approx(6.0 - 1.2 * t).epsilon(1e-14));
    const double xe = -0.25 + 0.12 * t;
    CHECK(b.mu[2] == doctest::Approx(xe).epsilon(1e-14));
    // xe - x = -0.5 + 0.12 t: below -c for t < 5/3 (k <= 5), above +c for t > 20/3 (k >= 26).
    if (k <= 5) {
      CHECK(b.mu[0] == doctest::Approx(xe).epsilon(1e-14));
    } else {
      CHECK(b.mu[0] == doctest::Approx(-0.05).epsilon(1e-14));  // x - d c
    }
    if (k >= 26) {
      CHECK(b.mu[1] == doctest::Approx(xe).epsilon(1e-14));
    } else {
      CHECK(b.mu[1] == doctest::Approx(0.55).epsilon(1e-14));  // x + d c
    }
  }
}

TEST_CASE("update_belief: p_left and v_lat are clipped to their ranges") {
  // Other straight ahead: the angle term is 0, so p_left = 0.5 - v_lat.
  CHECK(p_left_at(0.0, 5.0, 0.0) == doctest::Approx(0.5).epsilon(1e-15));
  CHECK(p_left_at(0.0, 5.0, 0.2) == doctest::Approx(0.3).epsilon(1e-15));
  CHECK(p_left_at(0.0, 5.0, 0.7) == 0.0);   // 0.5 - 0.7 < 0
  CHECK(p_left_at(0.0, 5.0, -0.7) == 1.0);  // 0.5 + 0.7 > 1
  // Other behind on the left at angle -0.7 pi: (-0.7 pi - pi/2)/pi + 0.5 = -0.7, so
  // p_left = -0.7 - clip(v_lat, -1, 1): 0.3 for v_lat = -1 and for -3 (unclipped -3
  // would give 2.3 -> 1), 0.2 for -0.9.
  const double x = std::cos(-0.7 * kPi), y = 4.0 * std::sin(-0.7 * kPi);
  CHECK(p_left_at(x, y, -1.0) == doctest::Approx(0.3).epsilon(1e-13));
  CHECK(p_left_at(x, y, -3.0) == doctest::Approx(0.3).epsilon(1e-13));  // v_lat clipped to -1
  CHECK(p_left_at(x, y, -0.9) == doctest::Approx(0.2).epsilon(1e-13));
}

TEST_CASE("update_belief: cultural bias b moves weight between the passing sides") {
  ConfigA a;
  a.o.x = 0.25;  // straight ahead, p_left = 0.5 - 0.12 = 0.38
  std::vector<BeliefPoint> belief;
  for (const double b : {0.0, 0.7, 1.0, 1.3, 2.0}) {
    a.params.cultural_bias = b;
    update_belief(a.params, a.width, a.ego_x, a.ego_y, a.o, belief);
    INFO("b = " << b);
    CHECK(belief[0].weight[0] == doctest::Approx(0.5 * (2.0 - b) * 0.38).epsilon(1e-14));
    CHECK(belief[0].weight[1] == doctest::Approx(0.5 * b * 0.62).epsilon(1e-14));
    CHECK(belief[0].weight[2] == 0.5);
  }
  // At p_left = 1/2 the passing weights sum to 1/2 whatever b; b > 1 favours the right.
  a.o.v_lat = 0.0;
  a.params.cultural_bias = 1.3;
  update_belief(a.params, a.width, a.ego_x, a.ego_y, a.o, belief);
  CHECK(belief[5].weight[0] + belief[5].weight[1] == doctest::Approx(0.5).epsilon(1e-15));
  CHECK(belief[5].weight[1] > belief[5].weight[0]);
}

TEST_CASE("update_belief: an agent walking -y (d = -1) sees the point-mirrored world the same way") {
  // Turning the whole scene by pi about the sidewalk's centre (x -> -x, y -> L - y,
  // heading + pi) must turn every mean by the same map and keep sds and weights.
  const ConfigA a;
  std::vector<BeliefPoint> belief, mirrored;
  update_belief(a.params, a.width, a.ego_x, a.ego_y, a.o, belief);
  CeiParams pm = a.params;
  pm.preferred_heading_rad = -kPi / 2;
  Observation om = a.o;
  om.x = -a.o.x;
  om.y = 15.0 - a.o.y;
  om.heading = a.o.heading + kPi;
  update_belief(pm, a.width, -a.ego_x, 15.0 - a.ego_y, om, mirrored);
  REQUIRE(mirrored.size() == belief.size());
  for (std::size_t k = 0; k < belief.size(); ++k) {
    INFO("k = " << k);
    for (int j = 0; j < 3; ++j) {
      CHECK(mirrored[k].mu[j] == doctest::Approx(-belief[k].mu[j]).epsilon(1e-12));
      CHECK(mirrored[k].sigma[j] == doctest::Approx(belief[k].sigma[j]).epsilon(1e-12));
      CHECK(mirrored[k].weight[j] == doctest::Approx(belief[k].weight[j]).epsilon(1e-12));
    }
    CHECK(mirrored[k].y == doctest::Approx(15.0 - belief[k].y).epsilon(1e-12));
  }
}

TEST_CASE("update_belief: a passing-side sd is negative within c of an edge and kept so") {
  ConfigA a;
  a.ego_x = -1.1;  // 0.15 m from the left edge: (0.15 - 0.3)/6 = -0.025
  std::vector<BeliefPoint> belief;
  update_belief(a.params, a.width, a.ego_x, a.ego_y, a.o, belief);
  CHECK(belief[0].sigma[0] == doctest::Approx(-0.025).epsilon(1e-13));
  CHECK(belief[0].sigma[1] == doctest::Approx((2.5 - 0.15 - 0.3) / 6.0).epsilon(1e-13));
}

TEST_CASE("collision_probability: w_y uses (2c)^2 and the erf mixture, by hand (MODEL 3.3)") {
  BeliefPoint b;
  const double mu[3] = {0.0, 0.5, 1.0}, sd[3] = {0.2, 0.1, 0.3}, w[3] = {0.25, 0.25, 0.5};
  for (int j = 0; j < 3; ++j) {
    b.mu[j] = mu[j];
    b.sigma[j] = sd[j];
    b.weight[j] = w[j];
  }
  b.y = 3.0;
  // px = 0.2, py = 3.3, c = 0.3: w_y = exp(-0.09 / 0.36) = exp(-1/4) (with 2c^2 it would
  // be exp(-1/2)); interval [-0.1, 0.5]: masses Phi(2.5) - Phi(-0.5) = 0.68525279594824,
  // Phi(0) - Phi(-6) = 0.49999999901341, Phi(-5/3) - Phi(-11/3) = 0.04766748588285;
  // P = exp(-1/4) (0.25 * 0.685... + 0.25 * 0.4999... + 0.5 * 0.0476...), mpmath to 30 digits.
  const double expected = 0.24933068887973012736848442386;
  CHECK_GOLDEN(collision_probability(b, 0.2, 3.3, 0.3), expected, 1e-13, 0.0, "P by hand");
  double dx = 0.0, dy = 0.0;
  CHECK_GOLDEN(collision_probability_grad(b, 0.2, 3.3, 0.3, &dx, &dy), expected, 1e-13, 0.0,
               "P (gradient variant)");
  // Same y: w_y = 1.
  CHECK_GOLDEN(collision_probability(b, 0.2, 3.0, 0.3), 0.320146941681837108757245093766, 1e-13, 0.0,
               "P at dy = 0");
}

TEST_CASE("collision_probability: a negative sd gives the negative of the mass (MODEL 3.2)") {
  // N(0, 0.2^2) inside [-0.1, 0.5] has mass 0.685252795948237; with sd -0.2 the erf
  // difference changes sign.
  const BeliefPoint pos = single_component(0.0, 0.2, 0.0), neg = single_component(0.0, -0.2, 0.0);
  CHECK_GOLDEN(collision_probability(pos, 0.2, 0.0, 0.3), 0.685252795948236968, 1e-13, 0.0, "sd +0.2");
  CHECK_GOLDEN(collision_probability(neg, 0.2, 0.0, 0.3), -0.685252795948236968, 1e-13, 0.0, "sd -0.2");
}

TEST_CASE("collision_probability: the guard at sd exactly 0 is a point mass, half at the edge") {
  // c = 0.25, mu = 0.5 (binary fractions, so |px - mu| == c holds exactly at px = 0.75).
  const BeliefPoint b = single_component(0.5, 0.0, 0.0);
  CHECK(collision_probability(b, 0.5, 0.0, 0.25) == 1.0);
  CHECK(collision_probability(b, 0.625, 0.0, 0.25) == 1.0);
  CHECK(collision_probability(b, 0.75, 0.0, 0.25) == 0.5);
  CHECK(collision_probability(b, 0.25, 0.0, 0.25) == 0.5);
  CHECK(collision_probability(b, 1.0, 0.0, 0.25) == 0.0);
  double dx = -1.0, dy = -1.0;
  CHECK(collision_probability_grad(b, 0.625, 0.0, 0.25, &dx, &dy) == 1.0);
  CHECK(dx == 0.0);
  CHECK(dy == 0.0);  // dy = 0 as well: b.y == py
  // The guard is the limit of a vanishing sd.
  const BeliefPoint thin = single_component(0.5, 1e-9, 0.0);
  CHECK(collision_probability(thin, 0.625, 0.0, 0.25) == doctest::Approx(1.0));
  CHECK(collision_probability(thin, 0.875, 0.0, 0.25) == doctest::Approx(0.0));
}

TEST_CASE("collision_probability_grad: derivatives match central differences") {
  BeliefPoint b;
  const double mu[3] = {-0.3, 0.4, 0.05}, sd[3] = {0.15, -0.05, 0.4}, w[3] = {0.3, 0.2, 0.5};
  for (int j = 0; j < 3; ++j) {
    b.mu[j] = mu[j];
    b.sigma[j] = sd[j];
    b.weight[j] = w[j];
  }
  b.y = 4.0;
  const double h = 1e-6;
  for (const double px : {-0.5, -0.1, 0.2, 0.45}) {
    for (const double py : {3.5, 4.1, 4.4}) {
      double dx = 0.0, dy = 0.0;
      const double p = collision_probability_grad(b, px, py, 0.3, &dx, &dy);
      CHECK(p == collision_probability(b, px, py, 0.3));
      const double fx =
          (collision_probability(b, px + h, py, 0.3) - collision_probability(b, px - h, py, 0.3)) / (2 * h);
      const double fy =
          (collision_probability(b, px, py + h, 0.3) - collision_probability(b, px, py - h, 0.3)) / (2 * h);
      INFO("px " << px << " py " << py);
      CHECK(dx == doctest::Approx(fx).epsilon(1e-6).scale(1.0));
      CHECK(dy == doctest::Approx(fy).epsilon(1e-6).scale(1.0));
    }
  }
}

TEST_CASE("collision_probability: one golden case by its own reading of the formula") {
  // The first golden collision case recomputed from MODEL 3.3 term by term here.
  const auto& c = test::golden_cases("collision_probability")[0];
  const auto& in = c.at("inputs");
  const auto& v = in.at("belief_point");
  const double px = in.at("plan_point")[0], py = in.at("plan_point")[1];
  const double r = in.at("comfortable_range");
  double sum = 0.0;
  for (int j = 0; j < 3; ++j) {
    const double mu = v[3 * j], sd = v[3 * j + 1], w = v[3 * j + 2];
    sum +=
        w * 0.5 *
        (std::erf((px + r - mu) / (sd * std::sqrt(2.0))) - std::erf((px - r - mu) / (sd * std::sqrt(2.0))));
  }
  const double y = v[9];
  const double by_hand = std::exp(-(y - py) * (y - py) / ((2 * r) * (2 * r))) * sum;
  CHECK_GOLDEN(by_hand, c.at("expected").at("probability"), 1e-10, 1e-13, c.at("name"));
}
