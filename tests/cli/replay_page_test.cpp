// The replay page's data: base64, the quantised plan and belief at the belief
// times, nulls for what does not apply, and text that cannot end its <script>.
#include "replay_page.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include <nlohmann/json.hpp>

using namespace salsa;
using namespace salsa::cli;

namespace {

std::vector<unsigned char> base64_decode(const std::string& s) {
  const std::string abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<unsigned char> out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (char c : s) {
    if (c == '=') break;
    acc = (acc << 6) | static_cast<std::uint32_t>(abc.find(c));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((acc >> bits) & 0xff));
    }
  }
  return out;
}

template <class T>
std::vector<T> decode(const nlohmann::json& j) {
  const std::vector<unsigned char> b = base64_decode(j.get<std::string>());
  std::vector<T> v(b.size() / sizeof(T));
  std::memcpy(v.data(), b.data(), v.size() * sizeof(T));
  return v;
}

// A tiny world: P = 4 plan rows, N = 2 belief points, R = 2 (rows 1 and 3 meet the belief points).
TraceDetailHeader tiny_header() {
  TraceDetailHeader h;
  h.plan_rows = 4;
  h.belief_points = 2;
  h.plan_stride = 2;
  return h;
}

// Two steps: agent 0 a CEI pedestrian, agent 1 a bicycle that stops after one step.
ReplayEpisode tiny_episode() {
  ReplayEpisode ep;
  ep.run = "eval-</script>";
  ep.row.end_state = "finished";
  ep.row.switches = {2.0, std::nullopt};
  TraceDetailEpisode& e = ep.detail;
  e.episode = 4;
  e.seed = 18446744073709551557ull;
  e.scenario = "evaluation";
  e.robot = "policy";
  e.kinds = {"cei", "bicycle"};
  e.thresholds = {0.65, std::numeric_limits<double>::quiet_NaN()};
  for (int k = 0; k < 2; ++k) {
    DetailStep s;
    s.agents[0].moved = true;
    s.agents[0].row.x = 0.1f * k;
    CeiDetail c;
    c.flags = static_cast<std::uint8_t>(k == 0 ? 1 : 7);
    c.risk_before = {0.5 + k, 1, 0.4, 0.1};
    c.risk_after = {0.25, 0, 0.2, 0.05};
    c.plan = {0.f, 1.f, 0.0104f, 2.f, 0.f, 3.f, -1.2345f, 40.f};  // rows 1 and 3: (0.0104, 2), (-1.2345, 40)
    for (int j = 0; j < 2; ++j)
      for (int f = 0; f < kBeliefPointFields; ++f) c.belief.push_back(0.01f * (f + 1) + j);
    s.agents[0].cei = c;
    s.agents[1].moved = k == 0;
    s.agents[1].row.u0 = 0.5f;
    e.steps.push_back(s);
  }
  return ep;
}

}  // namespace

TEST_CASE("base64_encode gives the RFC 4648 test vectors") {
  const std::pair<const char*, const char*> vectors[] = {{"", ""},
                                                         {"f", "Zg=="},
                                                         {"fo", "Zm8="},
                                                         {"foo", "Zm9v"},
                                                         {"foob", "Zm9vYg=="},
                                                         {"fooba", "Zm9vYmE="},
                                                         {"foobar", "Zm9vYmFy"}};
  for (const auto& [in, out] : vectors) CHECK(base64_encode(in, std::strlen(in)) == out);
}

TEST_CASE("the page data holds the plan at the belief times in mm and the belief with weights in 1e-4") {
  const std::string text = replay_data_json(tiny_header(), {tiny_episode()});
  CHECK(text.find("</") == std::string::npos);  // "</script>" in a name cannot end the data element
  const nlohmann::json d = nlohmann::json::parse(text);
  CHECK(d["world"]["belief_points"] == 2);
  const nlohmann::json& e = d["episodes"][0];
  CHECK(e["run"] == "eval-</script>");
  CHECK(e["seed"] == "18446744073709551557");
  CHECK(e["steps"] == 2);
  CHECK(e["switches"][0] == 2.0);
  CHECK(e["switches"][1].is_null());
  const nlohmann::json& a0 = e["agents"][0];
  CHECK(a0["n"] == 2);
  CHECK(a0["threshold"] == 0.65);
  CHECK(decode<std::int16_t>(a0["cei"]["plan"]) ==
        std::vector<std::int16_t>{10, 2000, -1235, 32767, 10, 2000, -1235, 32767});
  CHECK(decode<std::uint8_t>(a0["cei"]["flags"]) == std::vector<std::uint8_t>{1, 7});
  CHECK(decode<std::int16_t>(a0["cei"]["argmax"]) == std::vector<std::int16_t>{1, 0, 1, 0});
  const std::vector<float> risk = decode<float>(a0["cei"]["risk"]);
  REQUIRE(risk.size() == 12);
  CHECK(risk[0] == 0.5f);
  CHECK(risk[6] == 1.5f);
  CHECK(risk[4] == 0.2f);
  const std::vector<std::int16_t> belief = decode<std::int16_t>(a0["cei"]["belief"]);
  REQUIRE(belief.size() == 2 * 2 * 10);
  CHECK(belief[0] == 10);     // mu0 of point 0: 0.01 m
  CHECK(belief[6] == 700);    // weight0 of point 0: 0.07
  CHECK(belief[9] == 100);    // y of point 0: 0.1 m
  CHECK(belief[10] == 1010);  // mu0 of point 1: 1.01 m
  const nlohmann::json& a1 = e["agents"][1];
  CHECK(a1["kind"] == "bicycle");
  CHECK(a1["n"] == 1);
  CHECK(a1["threshold"].is_null());
  CHECK(a1["cei"].is_null());
  const std::vector<float> state = decode<float>(a1["state"]);
  REQUIRE(state.size() == 9);
  CHECK(state[5] == 0.5f);
}

TEST_CASE("the page has the escaped title, the data and no placeholder left") {
  const std::string page = replay_page_html("a <b> & \"c\" @@SALSA_DATA@@", tiny_header(), {tiny_episode()});
  CHECK(page.find("<title>a &lt;b&gt; &amp; &quot;c&quot; &#64;&#64;SALSA_DATA&#64;&#64;</title>") !=
        std::string::npos);
  CHECK(page.find("@@SALSA_") == std::string::npos);
  CHECK(page.find("\"episodes\":[{") != std::string::npos);
}

TEST_CASE("an agent that moves again after it stopped is refused") {
  ReplayEpisode ep = tiny_episode();
  ep.detail.steps.push_back(ep.detail.steps[0]);  // agent 1 moves at step 2 after it stopped at step 1
  CHECK_THROWS_WITH_AS(replay_data_json(tiny_header(), {ep}),
                       "episode 4: agent 1 moves again at step 2 after it stopped at step 1",
                       std::runtime_error);
}
