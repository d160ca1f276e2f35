#include "salsa/world/pedestrian_dynamics.hpp"

#include <cmath>

#include "salsa/core/validate.hpp"

namespace salsa {

bool PedestrianLimits::is_valid(std::string* error) const {
  SALSA_OPTION_GT(PedestrianLimits, max_lon_acc_mps2, 0.0);
  SALSA_OPTION_GT(PedestrianLimits, max_lat_acc_mps2, 0.0);
  SALSA_OPTION_GT(PedestrianLimits, max_angular_acc_radps2, 0.0);
  return true;
}

PedestrianState step_pedestrian_physical(const PedestrianState& s, double a_lon, double a_lat, double alpha,
                                         double h) {
  const double c = std::cos(s.psi);
  const double sn = std::sin(s.psi);
  const double xd = s.v_lon * c - s.v_lat * sn;
  const double yd = s.v_lon * sn + s.v_lat * c;
  const double ax = a_lon * c - a_lat * sn;
  const double ay = a_lon * sn + a_lat * c;
  const double half_h2 = 0.5 * h * h;
  PedestrianState next;
  next.x = s.x + xd * h + ax * half_h2;
  next.y = s.y + yd * h + ay * half_h2;
  next.psi = s.psi + s.omega * h + alpha * half_h2;
  next.v_lon = s.v_lon + a_lon * h;
  next.v_lat = s.v_lat + a_lat * h;
  next.omega = s.omega + alpha * h;
  return next;
}

PedestrianState step_pedestrian(const PedestrianState& s, const PedestrianInput& u,
                                const PedestrianLimits& limits, double h) {
  return step_pedestrian_physical(s, limits.max_lon_acc_mps2 * u.u_lon, limits.max_lat_acc_mps2 * u.u_lat,
                                  limits.max_angular_acc_radps2 * u.u_omega, h);
}

Body body_of(const PedestrianState& s) { return Body{s.x, s.y, s.psi, s.v_lon, s.v_lat, s.omega}; }

}  // namespace salsa
