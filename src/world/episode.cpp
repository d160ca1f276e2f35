#include "salsa/world/episode.hpp"

#include <cmath>

namespace salsa {

std::string_view to_string(EndState s) {
  switch (s) {
    case EndState::running: return "running";
    case EndState::finished: return "finished";
    case EndState::collision: return "collision";
    case EndState::out_of_bounds: return "out_of_bounds";
    case EndState::timeout: return "timeout";
  }
  return "unknown";
}

bool has_crossed_finish(const SidewalkParams& world, FinishLine line, double y) {
  switch (line) {
    case FinishLine::at_length: return y >= world.length_m;
    case FinishLine::at_zero: return y <= 0.0;
    case FinishLine::none: return false;
  }
  return false;
}

StepCheck check_step(const SidewalkParams& world, const std::array<Body, 2>& bodies,
                     std::array<AgentStatus, 2>& status, const std::array<bool, 2>& stop_when_finished,
                     double time_s) {
  // Active agents take part in every check; a finished one keeps its last state.
  auto active = [&](int i) { return status[i].present && !status[i].finished; };

  StepCheck result;
  if (active(0) && active(1)) {
    const double dx = bodies[0].x - bodies[1].x;
    const double dy = bodies[0].y - bodies[1].y;
    if (std::hypot(dx, dy) < world.collision_distance_m) {
      result.state = EndState::collision;
      return result;
    }
  }
  for (int i = 0; i < 2; ++i) {
    if (active(i) && std::abs(bodies[i].x) > 0.5 * world.width_m) {
      result.state = EndState::out_of_bounds;
      result.failed_agent = i;
      return result;
    }
  }
  for (int i = 0; i < 2; ++i) {
    if (active(i) && has_crossed_finish(world, status[i].finish, bodies[i].y)) {
      status[i].finished = true;
      status[i].finish_time_s = time_s;
    }
  }
  bool all_done = true;
  bool any_counted = false;
  for (int i = 0; i < 2; ++i) {
    if (!status[i].present || !stop_when_finished[i]) continue;
    any_counted = true;
    all_done = all_done && status[i].finished;
  }
  if (any_counted && all_done) {
    result.state = EndState::finished;
  } else if (time_s >= world.max_time_s - 1e-9) {
    result.state = EndState::timeout;
  }
  return result;
}

}  // namespace salsa
