// `salsa replay` end to end: --trace-detail changes no other output byte (and
// is the same on 1 and 2 threads), bad input is refused in one line with no
// file left behind, and the page runs in a real browser (headless Chromium):
// no JavaScript error, every episode and frame, the plan and the belief drawn
// where the trace puts them, a scrub bar that moves the frame, a screenshot
// that is not blank.
#include <doctest/doctest.h>

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "salsa/eval/trace_detail_file.hpp"

using namespace salsa;
namespace fs = std::filesystem;

namespace {

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

// summary.md without its wall times, which --no-wall-time leaves in (simulate's last
// column "median wall ms", evaluate's wall_s row): everything else must be equal.
std::string without_wall_time(const std::string& text) {
  const bool last_column = text.find("| median wall ms |") != std::string::npos;
  std::istringstream in(text);
  std::string out;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("| wall_s |", 0) == 0) continue;
    if (last_column && line.rfind("|", 0) == 0) line = line.substr(0, line.rfind('|', line.size() - 2));
    out += line + "\n";
  }
  return out;
}

// The files of a run folder that must not depend on --trace-detail or the thread count.
void check_same_outputs(const fs::path& a, const fs::path& b) {
  for (const char* f : {"episodes.csv", "traces.csv", "summary.md"}) {
    INFO((a / f).string() << " vs " << (b / f).string());
    std::string x = test::read_file(a / f), y = test::read_file(b / f);
    if (std::string(f) == "summary.md") {
      x = without_wall_time(x);
      y = without_wall_time(y);
    }
    CHECK(x.size() > 100);
    CHECK(x == y);
  }
}

// The chromium binary: $SALSA_CHROMIUM, else `chromium` on PATH; "" when there is none.
std::string find_chromium() {
  if (const char* env = std::getenv("SALSA_CHROMIUM"); env != nullptr && *env != '\0') return env;
  for (const char* dir : {"/usr/bin", "/usr/local/bin", "/bin"}) {
    const fs::path p = fs::path(dir) / "chromium";
    if (fs::exists(p)) return p.string();
  }
  return "";
}

// Runs headless chromium on `url` with `flags`; stdout to `out`, stderr (the console log) to `log`.
int run_chromium(const std::string& chromium, const std::string& flags, const std::string& url,
                 const fs::path& out, const fs::path& log) {
  const std::string cmd = "timeout 60 '" + chromium +
                          "' --headless --no-sandbox --disable-gpu --no-first-run --disable-extensions "
                          "--enable-logging=stderr --v=0 " +
                          flags + " '" + url + "' >" + quoted(out) + " 2>" + quoted(log) + " </dev/null";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string html_unescape(std::string s) {
  const std::pair<const char*, const char*> entities[] = {
      {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&amp;", "&"}};
  for (const auto& [from, to] : entities)
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + 1))
      s.replace(at, std::strlen(from), to);
  return s;
}

// Lines of chromium's log that report a JavaScript error.
std::vector<std::string> javascript_errors(const std::string& log) {
  std::vector<std::string> out;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);)
    if (line.find("CONSOLE") != std::string::npos &&
        (line.find("Uncaught") != std::string::npos || line.find("Error") != std::string::npos))
      out.push_back(line);
  return out;
}

// An 8-bit RGB or RGBA PNG decoded: width, height and one RGB triple per pixel.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint32_t> rgb;  // 0xRRGGBB per pixel, row by row
};

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

// Undoes the PNG row filters (None, Sub, Up, Average, Paeth) in place.
void unfilter(std::vector<unsigned char>& raw, int width, int height, int bpp) {
  const std::size_t stride = static_cast<std::size_t>(width) * bpp;
  std::vector<unsigned char> prev(stride, 0);
  for (int y = 0; y < height; ++y) {
    unsigned char* row = &raw[y * (stride + 1)];
    const int filter = row[0];
    unsigned char* px = row + 1;
    for (std::size_t i = 0; i < stride; ++i) {
      const int a = i >= static_cast<std::size_t>(bpp) ? px[i - bpp] : 0, b = prev[i],
                c = i >= static_cast<std::size_t>(bpp) ? prev[i - bpp] : 0;
      int pred = 0;
      if (filter == 1) pred = a;
      else if (filter == 2) pred = b;
      else if (filter == 3) pred = (a + b) / 2;
      else if (filter == 4) {
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        pred = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      px[i] = static_cast<unsigned char>(px[i] + pred);
    }
    std::copy(px, px + stride, prev.begin());
  }
}

Image read_png(const fs::path& path) {
  const std::string s = test::read_file(path);
  const auto* d = reinterpret_cast<const unsigned char*>(s.data());
  Image img;
  REQUIRE(s.size() > 33);
  REQUIRE(s.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
  int depth = 0, type = 0;
  std::string idat;
  for (std::size_t at = 8; at + 8 <= s.size();) {
    const std::uint32_t len = be32(d + at);
    const std::string tag = s.substr(at + 4, 4);
    if (tag == "IHDR") {
      img.width = static_cast<int>(be32(d + at + 8));
      img.height = static_cast<int>(be32(d + at + 12));
      depth = d[at + 16];
      type = d[at + 17];
    } else if (tag == "IDAT") {
      idat += s.substr(at + 8, len);
    }
    at += 12 + len;
  }
  REQUIRE(depth == 8);
  REQUIRE((type == 2 || type == 6));
  const int bpp = type == 6 ? 4 : 3;
  std::vector<unsigned char> raw(static_cast<std::size_t>(img.height) * (img.width * bpp + 1));
  uLongf size = raw.size();
  REQUIRE(uncompress(raw.data(), &size, reinterpret_cast<const Bytef*>(idat.data()), idat.size()) == Z_OK);
  REQUIRE(size == raw.size());
  unfilter(raw, img.width, img.height, bpp);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const unsigned char* p = &raw[y * (img.width * bpp + 1) + 1 + x * bpp];
      img.rgb.push_back((std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | p[2]);
    }
  return img;
}

// The JSON report the page's self-test leaves in <pre id="selftest">.
nlohmann::json selftest_report(const std::string& dom) {
  const std::string open = "<pre id=\"selftest\">";
  const std::size_t a = dom.find(open);
  REQUIRE_MESSAGE(a != std::string::npos, "no <pre id=\"selftest\"> in the dumped DOM");
  const std::size_t b = dom.find("</pre>", a);
  REQUIRE(b != std::string::npos);
  const std::string text = html_unescape(dom.substr(a + open.size(), b - a - open.size()));
  REQUIRE_MESSAGE(!text.empty(), "the self-test wrote no report (did the script run?)");
  return nlohmann::json::parse(text);
}

// Canvas position of world point (x, y) under the page's mapping.
std::pair<double, double> to_canvas(const nlohmann::json& m, double x, double y) {
  return {m["left"].get<double>() + y * m["scale"].get<double>(),
          m["top"].get<double>() + (m["xmax"].get<double>() - x) * m["scale"].get<double>()};
}

void check_point(const nlohmann::json& drawn, std::pair<double, double> want, const std::string& what) {
  INFO(what << ": drawn " << drawn.dump() << ", trace " << want.first << ", " << want.second);
  CHECK(std::abs(drawn[0].get<double>() - want.first) < 0.25);
  CHECK(std::abs(drawn[1].get<double>() - want.second) < 0.25);
}

}  // namespace

TEST_CASE("simulate --trace-detail changes no other output byte, and is the same on 1 and 2 threads") {
  const fs::path dir = test::scratch_dir("replay_simulate_bytes");
  const std::string common = "simulate --scenario different_sides --episodes 3 --seed 4 --no-wall-time ";
  const auto plain = test::run_salsa(common + "--threads 1 --out " + quoted(dir / "plain"), dir);
  const auto one =
      test::run_salsa(common + "--threads 1 --trace-detail 0,2 --out " + quoted(dir / "t1"), dir);
  const auto two =
      test::run_salsa(common + "--threads 2 --trace-detail 0,2 --out " + quoted(dir / "t2"), dir);
  REQUIRE(plain.exit_code == 0);
  REQUIRE(one.exit_code == 0);
  REQUIRE(two.exit_code == 0);
  CHECK_FALSE(fs::exists(dir / "plain" / "trace_detail.bin"));
  check_same_outputs(dir / "plain", dir / "t1");
  check_same_outputs(dir / "plain", dir / "t2");
  const std::string d1 = test::read_file(dir / "t1" / "trace_detail.bin");
  CHECK(d1.size() > 100000);
  CHECK(d1 == test::read_file(dir / "t2" / "trace_detail.bin"));
  const TraceDetailFile f = read_trace_detail(dir / "t1" / "trace_detail.bin");
  REQUIRE(f.episodes.size() == 2);
  CHECK(f.episodes[0].episode == 0);
  CHECK(f.episodes[1].episode == 2);
  CHECK(test::read_file(dir / "t1" / "config.json").find("\"trace_detail\": \"0,2\"") != std::string::npos);
}

TEST_CASE("evaluate --trace-detail changes no other output byte, and is the same on 1 and 2 threads") {
  const fs::path dir = test::scratch_dir("replay_evaluate_bytes");
  const std::string common = "evaluate --robot social-forces --episodes 3 --seed 2 --no-wall-time ";
  REQUIRE(test::run_salsa(common + "--threads 1 --out " + quoted(dir / "plain"), dir).exit_code == 0);
  REQUIRE(
      test::run_salsa(common + "--threads 1 --trace-detail 2 --out " + quoted(dir / "t1"), dir).exit_code ==
      0);
  REQUIRE(
      test::run_salsa(common + "--threads 2 --trace-detail 2 --out " + quoted(dir / "t2"), dir).exit_code ==
      0);
  check_same_outputs(dir / "plain", dir / "t1");
  check_same_outputs(dir / "plain", dir / "t2");
  CHECK(test::read_file(dir / "t1" / "trace_detail.bin") == test::read_file(dir / "t2" / "trace_detail.bin"));
  const TraceDetailFile f = read_trace_detail(dir / "t1" / "trace_detail.bin");
  REQUIRE(f.episodes.size() == 2);
  CHECK(f.episodes[1].kinds == std::array<std::string, 2>{"cei", "social-forces"});
}

TEST_CASE("simulate and evaluate refuse a bad --trace-detail in one line") {
  const fs::path dir = test::scratch_dir("replay_bad_detail");
  test::check_refused("simulate --episodes 3 --trace-detail 4 --out " + quoted(dir / "a"),
                      "--trace-detail 4: the run has only 3 episodes", dir);
  test::check_refused("evaluate --episodes 3 --trace-detail 1,3 --out " + quoted(dir / "b"),
                      "--trace-detail: episode 3 is not in the run (episodes 0..2)", dir);
  test::check_refused("evaluate --episodes 3 --trace-detail x --out " + quoted(dir / "b"),
                      "--trace-detail 'x': give a count N (the first N episodes)", dir);
}

TEST_CASE("replay refuses bad input in one line and leaves no page, not even a partial one") {
  const fs::path dir = test::scratch_dir("replay_refusals");
  REQUIRE(test::run_salsa(
              "simulate --scenario symmetric --episodes 2 --trace-detail 1 --out " + quoted(dir / "run"), dir)
              .exit_code == 0);
  REQUIRE(test::run_salsa(
              "simulate --scenario symmetric --episodes 2 --seed 9 --out " + quoted(dir / "other"), dir)
              .exit_code == 0);
  const fs::path page = dir / "page.html";
  test::check_refused("replay --out " + quoted(page),
                      "give one or more run folders written with --trace-detail", dir);
  test::check_refused("replay " + quoted(dir / "run"), "--out FILE.html: required", dir);
  test::check_refused("replay " + quoted(dir / "nope") + " --out " + quoted(page), "nope: not a folder", dir);
  test::check_refused(
      "replay " + quoted(dir / "other") + " --out " + quoted(page),
      "other: no trace_detail.bin; write one with `salsa simulate` or `salsa evaluate` --trace-detail", dir);
  test::check_refused("replay " + quoted(dir / "run") + " --out " + quoted(dir / "missing" / "p.html"),
                      "does not exist", dir);
  test::check_refused("replay " + quoted(dir / "run") + " --episodes 1-1 --out " + quoted(page),
                      "--episodes: episode 1 is not in", dir);
  test::check_refused("replay " + quoted(dir / "run") + " --episodes 0- --out " + quoted(page),
                      "--episodes '0-': give a count N", dir);
  // trace_detail.bin of one run beside episodes.csv of another.
  fs::copy_file(dir / "run" / "trace_detail.bin", dir / "other" / "trace_detail.bin");
  test::check_refused("replay " + quoted(dir / "other") + " --out " + quoted(page),
                      "the two files come from different runs", dir);
  // A damaged trace_detail.bin.
  std::string bytes = test::read_file(dir / "run" / "trace_detail.bin");
  bytes.resize(bytes.size() / 2);
  std::ofstream(dir / "other" / "trace_detail.bin", std::ios::binary) << bytes;
  test::check_refused("replay " + quoted(dir / "other") + " --out " + quoted(page), "is truncated", dir);
  CHECK_FALSE(fs::exists(page));
  // A failing replay leaves an existing page as it was.
  std::ofstream(page) << "old page";
  test::check_refused("replay " + quoted(dir / "other") + " --out " + quoted(page), "is truncated", dir);
  CHECK(test::read_file(page) == "old page");
  for (const auto& e : fs::directory_iterator(dir)) CHECK(e.path().extension() != ".tmp");
}

TEST_CASE(
    "the replay page runs in headless Chromium: episodes, frames, plan and belief where the trace has them") {
  const std::string chromium = find_chromium();
  REQUIRE_MESSAGE(!chromium.empty(),
                  "chromium not found: install it with scripts/setup.sh (the Debian package chromium) or set "
                  "SALSA_CHROMIUM to its path; this test is never skipped");
  const fs::path dir = test::scratch_dir("replay_browser");
  REQUIRE(
      test::run_salsa("simulate --scenario different_sides --episodes 2 --trace-detail 2 --threads 2 --out " +
                          quoted(dir / "pairs"),
                      dir)
          .exit_code == 0);
  REQUIRE(test::run_salsa(
              "evaluate --robot social-forces --episodes 2 --trace-detail 1-1 --out " + quoted(dir / "robot"),
              dir)
              .exit_code == 0);
  const fs::path page = dir / "page.html";
  const auto made = test::run_salsa(
      "replay " + quoted(dir / "pairs") + " " + quoted(dir / "robot") + " --out " + quoted(page), dir);
  INFO(made.err);
  REQUIRE(made.exit_code == 0);
  CHECK(made.out.find("3 episodes") != std::string::npos);
  const TraceDetailFile pairs = read_trace_detail(dir / "pairs" / "trace_detail.bin");
  const TraceDetailFile robot = read_trace_detail(dir / "robot" / "trace_detail.bin");
  std::vector<int> frames;
  for (const auto* f : {&pairs, &robot})
    for (const auto& e : f->episodes) frames.push_back(static_cast<int>(e.steps.size()));
  REQUIRE(frames.size() == 3);

  // The self-test: at a chosen step, the drawn coordinates; then the scrub bar and the step button.
  const TraceDetailEpisode& e0 = pairs.episodes[0];
  const int step = static_cast<int>(e0.steps.size()) / 2 + 3;
  const std::string url = "file://" + fs::absolute(page).string() + "#selftest=" + std::to_string(step);
  REQUIRE(run_chromium(chromium, "--dump-dom", url, dir / "dom.html", dir / "dom.log") == 0);
  const std::string log = test::read_file(dir / "dom.log");
  const std::vector<std::string> js_errors = javascript_errors(log);
  INFO("console: " << (js_errors.empty() ? "" : js_errors.front()));
  CHECK(js_errors.empty());
  const nlohmann::json r = selftest_report(test::read_file(dir / "dom.html"));
  INFO(r.dump().substr(0, 600));
  CHECK(r["errors"].empty());
  CHECK(r["episodes"] == 3);
  CHECK(r["panels"] == 3);
  CHECK(r["frames"].get<std::vector<int>>() == frames);
  CHECK(r["max_frame"] == *std::max_element(frames.begin(), frames.end()) - 1);
  const nlohmann::json& m = r["mapping"];
  const nlohmann::json& c = r["check"];
  CHECK(c["step"] == step);
  CHECK(c["frame"] == step);
  const AgentDetail& a0 = e0.steps[step].agents[0];
  REQUIRE(a0.cei.has_value());
  check_point(c["agent"], to_canvas(m, a0.row.x, a0.row.y), "agent 0");
  const int n = pairs.header.belief_points, stride = pairs.header.plan_stride;
  REQUIRE(c["plan"].size() == static_cast<std::size_t>(n));
  REQUIRE(c["belief"].size() == static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const int row = stride * (j + 1) - 1;
    check_point(c["plan"][j], to_canvas(m, a0.cei->plan[2 * row], a0.cei->plan[2 * row + 1]),
                "plan point " + std::to_string(j));
    const float* b = &a0.cei->belief[static_cast<std::size_t>(j) * kBeliefPointFields];
    for (int comp = 0; comp < 3; ++comp)
      check_point(c["belief"][j][comp], to_canvas(m, b[comp], b[9]),
                  "belief point " + std::to_string(j) + " component " + std::to_string(comp));
  }
  CHECK(c["plan_pixels_matching"].get<int>() >= n * 7 / 10);  // the plan dots are on the canvas
  CHECK(c["clock"].get<std::string>().find("step " + std::to_string(step) + " /") != std::string::npos);
  const int target = r["scrub"]["value"];
  CHECK(target != step);
  CHECK(r["scrub"]["frame"] == target);
  CHECK(r["scrub"]["clock"].get<std::string>().find("step " + std::to_string(target) + " /") !=
        std::string::npos);
  const TraceRow& moved = e0.steps[std::min<int>(target, frames[0] - 1)].agents[0].row;
  check_point(r["scrub"]["agent"], to_canvas(m, moved.x, moved.y), "agent 0 after the scrub");
  CHECK(r["step_button"]["frame"] == target + 1);

  // The screenshot: the window's size, and a drawing, not a blank page.
  const fs::path shot = dir / "shot.png";
  const std::string shot_url = "file://" + fs::absolute(page).string() + "#frame=" + std::to_string(step);
  REQUIRE(run_chromium(chromium, "--window-size=1200,900 --screenshot=" + quoted(shot), shot_url,
                       dir / "shot.out", dir / "shot.log") == 0);
  REQUIRE(fs::exists(shot));
  CHECK(fs::file_size(shot) > 20000);
  const Image img = read_png(shot);
  CHECK(img.width == 1200);
  CHECK(img.height == 900);
  std::map<std::uint32_t, int> colours;
  for (std::uint32_t p : img.rgb) ++colours[p];
  int most = 0;
  for (const auto& [colour, count] : colours) most = std::max(most, count);
  CHECK(colours.size() > 100);
  CHECK(img.rgb.size() - most > img.rgb.size() / 10);  // over 10 % of the pixels differ from the background
}
