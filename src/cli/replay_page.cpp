#include "replay_page.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "replay_template.hpp"

namespace salsa::cli {

namespace {

// A length [m] in millimetres, or a weight in units of 1e-4, as int16 (clamped).
std::int16_t quantise(double v, double per_unit) {
  if (!std::isfinite(v)) return 0;
  return static_cast<std::int16_t>(std::clamp(std::round(v * per_unit), -32767.0, 32767.0));
}

template <class T>
std::string encode(const std::vector<T>& v) {
  return base64_encode(v.data(), v.size() * sizeof(T));
}

nlohmann::json optional_json(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

// Steps 0 .. n - 1 in which the agent moved; throws when it moves again after a gap.
int moved_steps(const TraceDetailEpisode& e, int agent) {
  int n = 0;
  while (n < static_cast<int>(e.steps.size()) && e.steps[n].agents[agent].moved) ++n;
  for (std::size_t k = n; k < e.steps.size(); ++k)
    if (e.steps[k].agents[agent].moved)
      throw std::runtime_error("episode " + std::to_string(e.episode) + ": agent " + std::to_string(agent) +
                               " moves again at step " + std::to_string(k) + " after it stopped at step " +
                               std::to_string(n));
  return n;
}

// The CEI arrays of one agent's first n steps.
nlohmann::json cei_json(const TraceDetailHeader& h, const TraceDetailEpisode& e, int agent, int n) {
  std::vector<float> risk;
  std::vector<std::int16_t> argmax, plan, belief;
  std::vector<std::uint8_t> flags;
  for (int k = 0; k < n; ++k) {
    const AgentDetail& a = e.steps[k].agents[agent];
    if (!a.cei) throw std::runtime_error("a CEI step without its CEI detail");
    const CeiDetail& c = *a.cei;
    for (const RiskEvaluation* r : {&c.risk_before, &c.risk_after}) {
      risk.insert(risk.end(), {static_cast<float>(r->risk), static_cast<float>(r->collision_part),
                               static_cast<float>(r->side_part)});
    }
    argmax.push_back(static_cast<std::int16_t>(c.risk_before.argmax));
    argmax.push_back(static_cast<std::int16_t>(c.risk_after.argmax));
    flags.push_back(c.flags);
    for (int j = 0; j < h.belief_points; ++j) {
      const int row = h.plan_stride * (j + 1) - 1;  // the plan position at belief time t_j (MODEL 3.3)
      plan.push_back(quantise(c.plan[2 * row], 1000.0));
      plan.push_back(quantise(c.plan[2 * row + 1], 1000.0));
      const float* b = &c.belief[static_cast<std::size_t>(j) * kBeliefPointFields];
      for (int f = 0; f < kBeliefPointFields; ++f)
        belief.push_back(quantise(b[f], f >= 6 && f < 9 ? 1e4 : 1000.0));
    }
  }
  return {{"risk", encode(risk)},
          {"argmax", encode(argmax)},
          {"flags", encode(flags)},
          {"plan", encode(plan)},
          {"belief", encode(belief)}};
}

nlohmann::json agent_json(const TraceDetailHeader& h, const TraceDetailEpisode& e, int agent) {
  const int n = moved_steps(e, agent);
  std::vector<float> state;
  for (int k = 0; k < n; ++k) {
    const TraceRow& r = e.steps[k].agents[agent].row;
    state.insert(state.end(), {r.x, r.y, r.heading, r.v_lon, r.v_lat, r.u0, r.u1, r.u2, r.plan_mean_x});
  }
  const bool cei = e.kinds[agent] == "cei";
  nlohmann::json j = {{"kind", e.kinds[agent]},
                      {"threshold", cei ? nlohmann::json(e.thresholds[agent]) : nlohmann::json(nullptr)},
                      {"n", n},
                      {"state", encode(state)}};
  j["cei"] = cei ? cei_json(h, e, agent, n) : nlohmann::json(nullptr);
  return j;
}

nlohmann::json pair_json(const std::array<std::optional<double>, 2>& v) {
  return nlohmann::json::array({optional_json(v[0]), optional_json(v[1])});
}

nlohmann::json episode_json(const TraceDetailHeader& h, const ReplayEpisode& ep) {
  const TraceDetailEpisode& e = ep.detail;
  return {{"run", ep.run},
          {"robot", e.robot},
          {"scenario", e.scenario},
          {"episode", e.episode},
          {"seed", std::to_string(e.seed)},  // a string: a 64-bit seed does not fit a JS number
          {"end_state", ep.row.end_state},
          {"failed_agent", ep.row.failed_agent},
          {"duration_s", ep.row.duration_s},
          {"switches", pair_json(ep.row.switches)},
          {"max_norm_risk", pair_json(ep.row.max_norm_risk)},
          {"replans", pair_json(ep.row.replans)},
          {"solver_failures", pair_json(ep.row.solver_failures)},
          {"min_distance", optional_json(ep.row.min_distance_m)},
          {"steps", e.steps.size()},
          {"agents", nlohmann::json::array({agent_json(h, e, 0), agent_json(h, e, 1)})}};
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '@': out += "&#64;"; break;  // no placeholder can come from a title
      default: out += c;
    }
  }
  return out;
}

// Replaces every `key` in `text` by `value`; throws unless there are `expected` of them.
void substitute(std::string& text, const std::string& key, const std::string& value, int expected) {
  int found = 0;
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + value.size())) {
    text.replace(at, key.size(), value);
    ++found;
  }
  if (found != expected)
    throw std::logic_error("replay template: " + std::to_string(found) + " " + key + ", expected " +
                           std::to_string(expected));
}

}  // namespace

std::string base64_encode(const void* data, std::size_t size) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (std::size_t i = 0; i < size; i += 3) {
    const std::uint32_t b = (std::uint32_t{p[i]} << 16) | (i + 1 < size ? std::uint32_t{p[i + 1]} << 8 : 0) |
                            (i + 2 < size ? std::uint32_t{p[i + 2]} : 0);
    out += kAlphabet[(b >> 18) & 63];
    out += kAlphabet[(b >> 12) & 63];
    out += i + 1 < size ? kAlphabet[(b >> 6) & 63] : '=';
    out += i + 2 < size ? kAlphabet[b & 63] : '=';
  }
  return out;
}

std::string replay_data_json(const TraceDetailHeader& h, const std::vector<ReplayEpisode>& episodes) {
  nlohmann::json data = {{"format", 1},
                         {"generator", std::string("salsa ") + SALSA_VERSION},
                         {"world",
                          {{"width", h.width_m},
                           {"length", h.length_m},
                           {"dt", h.dt_s},
                           {"collision_distance", h.collision_distance_m},
                           {"wheelbase", h.wheelbase_m},
                           {"plan_rows", h.plan_rows},
                           {"belief_points", h.belief_points},
                           {"plan_stride", h.plan_stride}}}};
  nlohmann::json list = nlohmann::json::array();
  for (const ReplayEpisode& e : episodes) list.push_back(episode_json(h, e));
  data["episodes"] = std::move(list);
  std::string text = data.dump();
  // Inside <script>, "</" could end the element: JSON allows "\/" for "/".
  for (std::size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at + 3))
    text.replace(at, 2, "<\\/");
  return text;
}

std::string replay_page_html(const std::string& title, const TraceDetailHeader& header,
                             const std::vector<ReplayEpisode>& episodes) {
  std::string page = replay_template();
  substitute(page, "@@SALSA_TITLE@@", html_escape(title), 2);
  substitute(page, "@@SALSA_DATA@@", replay_data_json(header, episodes), 1);
  return page;
}

}  // namespace salsa::cli
