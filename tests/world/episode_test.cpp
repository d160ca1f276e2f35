// End conditions of MODEL 1: priority collision > out of bounds > finish,
// per-agent finish lines, finished agents leave the collision checks.
#include "salsa/world/episode.hpp"

#include <doctest/doctest.h>

#include "test_util.hpp"

using namespace salsa;

namespace {

std::array<AgentStatus, 2> two_walkers() {
  std::array<AgentStatus, 2> s;
  s[0].finish = FinishLine::at_length;
  s[1].finish = FinishLine::at_zero;
  return s;
}

Body at(double x, double y) { return test::body_at(x, y); }

}  // namespace

TEST_CASE("collision wins over out of bounds, which wins over finish") {
  SidewalkParams w;
  auto s = two_walkers();
  // Both out of bounds on the same side, 0.1 m apart: a collision.
  StepCheck c = check_step(w, {at(1.3, 5.0), at(1.3, 5.1)}, s, {true, true}, 1.0);
  CHECK(c.state == EndState::collision);
  s = two_walkers();
  // Agent 1 leaves the sidewalk while agent 0 finishes: out of bounds.
  c = check_step(w, {at(0.0, 15.2), at(-1.3, 3.0)}, s, {true, true}, 1.0);
  CHECK(c.state == EndState::out_of_bounds);
  CHECK(c.failed_agent == 1);
  CHECK_FALSE(s[0].finished);
}

TEST_CASE("finish lines are per agent and direction, the episode ends when all have finished") {
  SidewalkParams w;
  auto s = two_walkers();
  // At t = 0 agent 1 stands on y = L: that is not its finish line.
  StepCheck c = check_step(w, {at(0.0, 0.0), at(0.0, 15.0)}, s, {true, true}, 0.05);
  CHECK(c.state == EndState::running);
  c = check_step(w, {at(0.0, 15.0), at(0.5, 4.0)}, s, {true, true}, 10.0);
  CHECK(c.state == EndState::running);
  CHECK(s[0].finished);
  CHECK(s[0].finish_time_s == 10.0);
  // A finished agent no longer collides: agent 1 walks through its spot.
  c = check_step(w, {at(0.0, 15.0), at(0.0, 15.0 - 0.1)}, s, {true, true}, 10.05);
  CHECK(c.state == EndState::running);
  c = check_step(w, {at(0.0, 15.0), at(0.0, -0.01)}, s, {true, true}, 12.0);
  CHECK(c.state == EndState::finished);
}

TEST_CASE("only the agents that count end the episode, time runs out at max_time_s") {
  SidewalkParams w;
  auto s = two_walkers();
  StepCheck c = check_step(w, {at(0.0, 5.0), at(0.0, -0.1)}, s, {false, true}, 5.0);
  CHECK(c.state == EndState::finished);  // RL training: the robot finishing ends it
  s = two_walkers();
  c = check_step(w, {at(0.0, 5.0), at(0.5, 9.0)}, s, {true, true}, 30.0);
  CHECK(c.state == EndState::timeout);
  CHECK(to_string(c.state) == "timeout");
  CHECK(w.max_steps() == 600);
}

TEST_CASE("an absent agent takes part in nothing") {
  SidewalkParams w;
  auto s = two_walkers();
  s[0].present = false;
  StepCheck c = check_step(w, {at(5.0, 5.0), at(0.0, 5.0)}, s, {true, true}, 1.0);
  CHECK(c.state == EndState::running);
  c = check_step(w, {at(5.0, 5.0), at(0.0, -0.01)}, s, {true, true}, 2.0);
  CHECK(c.state == EndState::finished);
}

TEST_CASE("SidewalkParams::is_valid names the field") {
  SidewalkParams w;
  std::string err;
  CHECK(w.is_valid(&err));
  w.dt_s = 0.0;
  CHECK_FALSE(w.is_valid(&err));
  CHECK(err.find("SidewalkParams::dt_s = 0: must be finite and > 0") != std::string::npos);
}
