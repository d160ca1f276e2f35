#include "salsa/rl/episode_loop.hpp"
#include "salsa/core/clock.hpp"

#include <chrono>

namespace salsa {

EpisodeTotals run_episode(const EnvParams& params, EnvState& s, const EpisodeHooks& hooks) {
  const auto t0 = std::chrono::steady_clock::now();
  const int max_steps = params.world.max_steps();
  EpisodeTotals totals;
  double risk_sum = 0.0;
  int risk_steps = 0;
  float obs[kObservationSize];
  bool done = false;
  std::vector<TraceRow> rows;  // this step's rows when the detailed trace needs them
  std::vector<TraceRow>* trace = hooks.detail != nullptr ? &rows : hooks.trace;
  while (!done && s.step < max_steps) {
    const int k = s.step;
    BicycleInput u;
    if (hooks.act) {
      observe(params, s, obs);
      u = hooks.act(k, obs);
    }
    const bool ped_walking = s.spec.opponent == Opponent::cei && !s.status[0].finished;
    rows.clear();
    const EnvStep r = step_env(params, s, u, trace);
    if (hooks.detail != nullptr) {
      hooks.detail->push_back(detail_step(s, rows));
      if (hooks.trace != nullptr) hooks.trace->insert(hooks.trace->end(), rows.begin(), rows.end());
    }
    if (ped_walking) {
      risk_sum += s.cei.risk_before.risk;
      ++risk_steps;
    }
    if (hooks.after_step) hooks.after_step(k, r);
    totals.ret += r.reward;
    done = r.done;
  }
  totals.mean_cei_risk = risk_steps > 0 ? risk_sum / risk_steps : kNotApplicable;
  s.wall_s += seconds_since(t0);
  return totals;
}

}  // namespace salsa
