// What an agent shows the others: position, heading and body-frame velocity.
#pragma once

namespace salsa {

// The observable part of any agent (pedestrian, robot). The CEI pedestrian's
// perception reads exactly these numbers (MODEL 3.1, 5).
struct Body {
  double x = 0.0;        // [m] lateral world position
  double y = 0.0;        // [m] longitudinal world position
  double heading = 0.0;  // [rad] world heading, +pi/2 walks towards +y
  double v_lon = 0.0;    // [m/s] body-frame velocity along the heading
  double v_lat = 0.0;    // [m/s] body-frame velocity to the agent's own left
  double omega = 0.0;    // [rad/s] angular velocity
};

}  // namespace salsa
