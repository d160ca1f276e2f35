#include "salsa/rl/episode_detail.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>

namespace salsa {

namespace {

// The belief points flattened, kBeliefPointFields floats each.
std::vector<float> flatten_belief(const std::vector<BeliefPoint>& belief) {
  std::vector<float> out;
  out.reserve(belief.size() * kBeliefPointFields);
  for (const BeliefPoint& b : belief) {
    for (double v : b.mu) out.push_back(static_cast<float>(v));
    for (double v : b.sigma) out.push_back(static_cast<float>(v));
    for (double v : b.weight) out.push_back(static_cast<float>(v));
    out.push_back(static_cast<float>(b.y));
  }
  return out;
}

}  // namespace

void check_detail_slots(const std::vector<int>& slots, int total) {
  std::set<int> seen;
  for (const int slot : slots) {
    if (slot < 0 || slot >= total)
      throw std::invalid_argument("detailed trace: slot " + std::to_string(slot) + " is not in the run's " +
                                  std::to_string(total) + " episodes");
    if (!seen.insert(slot).second)
      throw std::invalid_argument("detailed trace: slot " + std::to_string(slot) + " is listed twice");
  }
}

std::vector<int> prepare_detail(const DetailRequest& request, int total) {
  std::vector<int> entry(static_cast<std::size_t>(std::max(total, 0)), -1);
  if (request.out == nullptr) return entry;
  check_detail_slots(request.slots, total);
  for (std::size_t i = 0; i < request.slots.size(); ++i) entry[request.slots[i]] = static_cast<int>(i);
  request.out->assign(request.slots.size(), {});
  for (std::size_t i = 0; i < request.slots.size(); ++i) (*request.out)[i].slot = request.slots[i];
  return entry;
}

std::array<std::string, 2> detail_kinds(const EpisodeSpec& spec) {
  std::array<std::string, 2> kinds;
  kinds[0] = std::string(to_string(spec.opponent));
  switch (spec.robot) {
    case RobotKind::bicycle: kinds[1] = "bicycle"; break;
    case RobotKind::social_forces: kinds[1] = "social-forces"; break;
    case RobotKind::cei_pedestrian: kinds[1] = "cei"; break;
  }
  return kinds;
}

CeiDetail cei_detail(const CeiState& state) {
  CeiDetail d;
  d.termination = state.last_replan.termination;
  d.evaluations = state.last_replan.evaluations;
  d.risk_before = state.risk_before;
  d.risk_after = state.risk_after;
  d.observed = state.observed;
  const auto& pos = state.rollout.position;
  d.plan.reserve(static_cast<std::size_t>(pos.rows()) * 2);
  for (Eigen::Index i = 0; i < pos.rows(); ++i) {
    d.plan.push_back(static_cast<float>(pos(i, 0)));
    d.plan.push_back(static_cast<float>(pos(i, 1)));
  }
  d.belief = flatten_belief(state.belief);
  return d;
}

DetailStep detail_step(const EnvState& state, const std::vector<TraceRow>& rows) {
  DetailStep step;
  for (const TraceRow& row : rows) {
    AgentDetail& a = step.agents[row.agent];
    a.moved = true;
    a.row = row;
    if (row.replanned < 0) continue;  // not a CEI pedestrian
    const CeiState& cei = row.agent == 0 ? state.cei : state.robot_cei;
    a.cei = cei_detail(cei);
    // Every CEI agent makes its first plan at step 0; later solves are the counted replans.
    const bool solved = row.replanned == 1 || row.step == 0;
    a.cei->flags =
        static_cast<std::uint8_t>((solved ? kDetailSolved : 0) | (row.replanned == 1 ? kDetailReplanned : 0) |
                                  (solved && !cei.last_replan.success() ? kDetailSolveFailed : 0));
  }
  return step;
}

}  // namespace salsa
