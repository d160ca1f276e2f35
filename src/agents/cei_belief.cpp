#include "salsa/agents/cei_belief.hpp"

#include <algorithm>
#include <cmath>

namespace salsa {

namespace {

constexpr double kSqrt2 = 1.4142135623730951;
constexpr double kTwoOverSqrtPi = 1.1283791670955126;

// Mass of N(mu, sd^2) inside [px - c, px + c]; sd may be negative (MODEL 3.2);
// sd == 0 is a point mass (half weight on the interval's edge).
double interval_mass(double mu, double sd, double px, double c) {
  if (sd == 0.0) {
    const double d = std::abs(px - mu);
    return d < c ? 1.0 : (d == c ? 0.5 : 0.0);
  }
  const double s = 1.0 / (sd * kSqrt2);
  return 0.5 * (std::erf((px + c - mu) * s) - std::erf((px - c - mu) * s));
}

// d interval_mass / d px.
double interval_mass_dpx(double mu, double sd, double px, double c) {
  if (sd == 0.0) return 0.0;
  const double s = 1.0 / (sd * kSqrt2);
  const double a = (px + c - mu) * s;
  const double b = (px - c - mu) * s;
  return 0.5 * kTwoOverSqrtPi * s * (std::exp(-a * a) - std::exp(-b * b));
}

// d^2 interval_mass / d px^2.
double interval_mass_d2px(double mu, double sd, double px, double c) {
  if (sd == 0.0) return 0.0;
  const double s = 1.0 / (sd * kSqrt2);
  const double a = (px + c - mu) * s;
  const double b = (px - c - mu) * s;
  return kTwoOverSqrtPi * s * s * (b * std::exp(-b * b) - a * std::exp(-a * a));
}

}  // namespace

Observation initial_observation(double own_v_lon, double own_v_lat, double own_heading) {
  Observation o;
  o.v_lon = own_v_lon;
  o.v_lat = own_v_lat;
  o.heading = -own_heading;
  return o;
}

void update_perception(const CeiParams& params, double dt_s, const Body& other, Observation& observed,
                       std::mt19937_64& rng) {
  double noise[3] = {0.0, 0.0, 0.0};
  if (params.perception_noise) {
    std::normal_distribution<double> normal(0.0, params.perception_noise_scale * std::sqrt(dt_s));
    for (double& n : noise) n = normal(rng);
  }
  const double k = params.perception_gain;
  observed.x = other.x;
  observed.y = other.y;
  observed.v_lon = std::max(observed.v_lon + k * (other.v_lon - observed.v_lon) + noise[0], 0.0);
  observed.v_lat += k * (other.v_lat - observed.v_lat) + noise[1];
  observed.heading += k * (other.heading - observed.heading) + noise[2];
}

void update_belief(const CeiParams& params, double width_m, double ego_x, double ego_y, const Observation& o,
                   std::vector<BeliefPoint>& belief) {
  const int n = params.belief_points();
  belief.resize(n);
  const double pi = 3.14159265358979323846;
  const double c = params.comfortable_range_m;
  const double b = params.cultural_bias;
  const double d = params.preferred_heading_rad > 0.0 ? 1.0 : -1.0;
  const double x_left = -d * width_m / 2.0;
  double p_left = (std::atan2((o.y - ego_y) / 4.0, o.x - ego_x) - params.preferred_heading_rad) / pi + 0.5 -
                  std::clamp(o.v_lat, -1.0, 1.0);
  p_left = std::clamp(p_left, 0.0, 1.0);
  const double p_right = 1.0 - p_left;
  const double space_left = std::abs(x_left - ego_x);
  const double sd_left = (space_left - c) / 6.0;
  const double sd_right = (width_m - space_left - c) / 6.0;
  const double w_left = params.ego_effect_weight * (2.0 - b) * p_left;
  const double w_right = params.ego_effect_weight * b * p_right;
  const double ch = std::cos(o.heading), sh = std::sin(o.heading);
  const double vy = sh * o.v_lon;  // no lateral-velocity term (MODEL 3.2)
  const double vx = ch * o.v_lon - sh * o.v_lat;
  for (int k = 0; k < n; ++k) {
    const double t = (k + 1) / params.planning_frequency_hz;
    BeliefPoint& p = belief[k];
    p.y = o.y + vy * t;
    const double xe = o.x + vx * t;
    p.mu[0] = d * (xe - ego_x) < -c ? xe : ego_x - d * c;
    p.mu[1] = d * (xe - ego_x) > c ? xe : ego_x + d * c;
    p.mu[2] = xe;
    p.sigma[0] = sd_left;
    p.sigma[1] = sd_right;
    p.sigma[2] = 0.5 * t * t * (params.expected_lateral_acc / 3.0);
    p.weight[0] = w_left;
    p.weight[1] = w_right;
    p.weight[2] = params.heading_weight;
  }
}

double collision_probability(const BeliefPoint& b, double px, double py, double c) {
  const double dy = b.y - py;
  const double w_y = std::exp(-dy * dy / (4.0 * c * c));  // (2c)^2, not 2c^2
  double sum = 0.0;
  for (int j = 0; j < 3; ++j) sum += b.weight[j] * interval_mass(b.mu[j], b.sigma[j], px, c);
  return w_y * sum;
}

double collision_probability_grad(const BeliefPoint& b, double px, double py, double c, double* d_px,
                                  double* d_py) {
  const double dy = b.y - py;
  const double w_y = std::exp(-dy * dy / (4.0 * c * c));
  double sum = 0.0, dsum = 0.0;
  for (int j = 0; j < 3; ++j) {
    sum += b.weight[j] * interval_mass(b.mu[j], b.sigma[j], px, c);
    dsum += b.weight[j] * interval_mass_dpx(b.mu[j], b.sigma[j], px, c);
  }
  *d_px = w_y * dsum;
  *d_py = w_y * sum * (2.0 * dy / (4.0 * c * c));
  return w_y * sum;
}

double collision_probability_hessian(const BeliefPoint& b, double px, double py, double c, double grad[2],
                                     double hess[3]) {
  const double dy = b.y - py;
  const double k = 1.0 / (4.0 * c * c);
  const double w_y = std::exp(-dy * dy * k);
  const double dw = w_y * 2.0 * dy * k;                        // d w_y / d py
  const double d2w = w_y * (4.0 * dy * dy * k * k - 2.0 * k);  // d^2 w_y / d py^2
  double sum = 0.0, dsum = 0.0, d2sum = 0.0;
  for (int j = 0; j < 3; ++j) {
    sum += b.weight[j] * interval_mass(b.mu[j], b.sigma[j], px, c);
    dsum += b.weight[j] * interval_mass_dpx(b.mu[j], b.sigma[j], px, c);
    d2sum += b.weight[j] * interval_mass_d2px(b.mu[j], b.sigma[j], px, c);
  }
  grad[0] = w_y * dsum;
  grad[1] = dw * sum;
  hess[0] = w_y * d2sum;
  hess[1] = dw * dsum;
  hess[2] = d2w * sum;
  return w_y * sum;
}

}  // namespace salsa
