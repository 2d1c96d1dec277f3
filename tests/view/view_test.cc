// `herd view` and `herd render --video`: what the page shows at a time is where the result JSON says (read back
// from headless Chromium and checked on its screenshots), deep links, the controls (slider, frame steps, link,
// hover), no console errors, no request leaving the file, bounded size, deterministic bytes; the video's frame
// count, size and a decoded frame; bad input (exit 2, one line naming the file and the rule, nothing written).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "herd/mission/batch.h"
#include "herd/mission/result.h"
#include "herd/render/palette.h"
#include "herd/render/view.h"
#include "tests/view/browser.h"
#include "tests/render/png_image.h"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using herd::render::RenderColor;
namespace col = herd::render::render_colors;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
void write(const std::string& path, const std::string& s) { std::ofstream(path, std::ios::binary) << s; }

struct Proc {
  int code{-1};
  std::string out, err;
};

//! Runs a shell command in `dir`, capturing stdout and stderr.
Proc sh(const std::string& cmd, const std::string& dir) {
  const std::string out = dir + "/stdout.txt", err = dir + "/stderr.txt";
  const int status = std::system(("cd '" + dir + "' && " + cmd + " >'" + out + "' 2>'" + err + "' </dev/null").c_str());
  Proc r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}
Proc herd(const std::string& args, const std::string& dir) { return sh(std::string("'") + HERD_EXE + "' " + args, dir); }

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

//! A folder per test, removed when it passes.
std::string test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = fs::temp_directory_path() / ("herd_view_" + std::to_string(::getpid()) + "_" + info->name());
  fs::create_directories(d);
  return d.string();
}
//! Removes the test's folder when the test passed, after everything declared later (the browser) is gone.
struct DirGuard {
  std::string dir;
  ~DirGuard() {
    std::error_code ec;
    if (!::testing::Test::HasFailure()) fs::remove_all(dir, ec);
  }
};

//! A run shared by the tests of this process: `herd run|simulate SCENARIO` once, into a folder kept until exit.
const std::string& shared_run(const std::string& command, const std::string& scenario) {
  static std::map<std::string, std::string> done;
  auto it = done.find(scenario);
  if (it != done.end()) return it->second;
  const fs::path d = fs::temp_directory_path() / ("herd_view_runs_" + std::to_string(::getpid()));
  fs::create_directories(d);
  const std::string res = (d / (scenario + ".result.json")).string();
  const Proc p = herd(command + " '" + HERD_DATA_DIR + "/scenarios/" + scenario + ".json' -o '" + res + "'", d.string());
  EXPECT_LE(p.code, 1) << p.err;
  static struct Cleanup {
    fs::path d;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(d, ec);
    }
  } cleanup{d};
  return done.emplace(scenario, res).first->second;
}

// ---- the browser -------------------------------------------------------------------------------------------

bool have(const char* tool) { return tool[0] != '\0'; }

//! What the page says at a time: its state (window.herdView.state()), the errors it caught, Chromium's log.
struct PageState {
  json state;
  std::string errors;
  std::string log;
};

std::string file_url(const std::string& html, double t) {
  std::ostringstream url;
  url << "file://" << fs::absolute(html).string();
  if (t >= 0) url << "#t=" << t;
  return url.str();
}

//! The page opened at html#t=T in the browser: its state, the errors it caught, what the browser logged.
PageState page_state(herd_test::Browser& b, const std::string& html, double t, const std::string& dir) {
  b.open(file_url(html, t));
  PageState s;
  s.state = b.eval("herdView.state()");
  s.errors = b.eval("document.getElementById('herd-errors').textContent").get<std::string>();
  s.log = b.console() + slurp(dir + "/chromium.log");
  return s;
}

//! Console messages (our page logs none; errors and CSP violations would appear here).
std::string console_lines(const std::string& log) {
  std::istringstream in(log);
  std::string line, out;
  while (std::getline(in, line))
    if (line.find(":CONSOLE") != std::string::npos) out += line + "\n";
  return out;
}

using herd::test::Image;
using herd::test::read_png;

bool near(const std::array<int, 3>& v, const RenderColor& c, int tol) {
  return std::abs(v[0] - c.r) <= tol && std::abs(v[1] - c.g) <= tol && std::abs(v[2] - c.b) <= tol;
}

//! A screenshot of the page as it is now.
Image screenshot(herd_test::Browser& b, const std::string& dir, const std::string& name) {
  const std::string png = dir + "/" + name + ".png";
  write(png, b.screenshot());
  return read_png(png);
}

// ---- the result JSON -----------------------------------------------------------------------------------------

//! Points of trajectory key `key` ("herd", "herders") at time t, interpolated like the page.
std::vector<std::vector<double>> at_time(const json& result, const std::string& key, double t) {
  const json& tr = result["simulation"]["trajectory"];
  const std::vector<double> ts = tr["t"].get<std::vector<double>>();
  std::size_t k = 0;
  while (k + 2 < ts.size() && ts[k + 1] <= t) ++k;
  const double w = std::clamp((t - ts[k]) / (ts[k + 1] - ts[k]), 0.0, 1.0);
  std::vector<std::vector<double>> out;
  for (std::size_t i = 0; i < tr[key][k].size(); ++i) {
    std::vector<double> p;
    for (std::size_t c = 0; c < tr[key][k][i].size(); ++c) {
      const double a = tr[key][k][i][c], b = tr[key][k + 1][i][c];
      p.push_back(a + w * (b - a));
    }
    out.push_back(p);
  }
  return out;
}

double t_end(const json& result) { return result["simulation"]["trajectory"]["t"].back().get<double>(); }

//! The page at t shows every sheep and herder where the result says (to 2 mm: positions are kept in mm).
void expect_positions(const PageState& s, const json& result, double t) {
  for (const char* key : {"herd", "herders"}) {
    const auto want = at_time(result, key, t);
    const json& got = s.state[key];
    ASSERT_EQ(got.size(), want.size()) << key;
    for (std::size_t i = 0; i < want.size(); ++i)
      for (std::size_t c = 0; c < want[i].size(); ++c)
        EXPECT_NEAR(got[i][c].get<double>(), want[i][c], 2e-3) << key << " " << i << " axis " << c << " at t=" << t;
  }
}

//! The page opened at RUN.html#t=t1 and #t=t2 (deep links; past the end is the last moment): its state is at
//! that time with everyone where the result says; on its screenshots the sheep are drawn at the pixels the page
//! reports, and where a sheep was at t1 the t2 picture shows no sheep (it moved on). Returns the two states.
std::array<PageState, 2> expect_herd_moves_on_screen(herd_test::Browser& browser, const std::string& html,
                                                     const json& result, const std::string& dir, double t1, double t2) {
  const PageState s1 = page_state(browser, html, t1, dir);
  const Image a = screenshot(browser, dir, "t1");
  const PageState s2 = page_state(browser, html, t2, dir);
  const Image b = screenshot(browser, dir, "t2");
  EXPECT_NEAR(s1.state["t"].get<double>(), std::min(t1, t_end(result)), 1e-6) << "#t= deep link";
  EXPECT_NEAR(s2.state["t"].get<double>(), std::min(t2, t_end(result)), 1e-6) << "#t= deep link";
  expect_positions(s1, result, t1);
  expect_positions(s2, result, t2);
  EXPECT_GT(a.width, 0);
  EXPECT_GT(b.width, 0);
  if (a.width == 0 || b.width == 0) return {s1, s2};
  const json& p1 = s1.state["px"]["herd"];
  const json& p2 = s2.state["px"]["herd"];
  std::size_t drawn1 = 0, drawn2 = 0, moved = 0, gone = 0;
  for (std::size_t i = 0; i < p1.size(); ++i) {
    const double x1 = p1[i][0], y1 = p1[i][1], x2 = p2[i][0], y2 = p2[i][1];
    drawn1 += near(a.at(x1, y1), col::kHerd, 12);
    drawn2 += near(b.at(x2, y2), col::kHerd, 12);
    if (std::hypot(x2 - x1, y2 - y1) > 12.0) {
      ++moved;
      gone += !near(b.at(x1, y1), col::kHerd, 12);
    }
  }
  // Sheep may hide one another in a tight herd: most of them must show.
  EXPECT_GE(2 * drawn1, p1.size()) << drawn1 << " of " << p1.size() << " sheep drawn at t1";
  EXPECT_GE(2 * drawn2, p2.size()) << drawn2 << " of " << p2.size() << " sheep drawn at t2";
  EXPECT_GT(moved, 0u) << "the herd did not move on screen between t1 and t2";
  EXPECT_GE(2 * gone, moved) << gone << " of " << moved << " moved sheep left their t1 place";
  for (const PageState* s : {&s1, &s2}) {
    EXPECT_EQ(s->errors, "");
    EXPECT_EQ(console_lines(s->log), "");
  }
  EXPECT_EQ(browser.console(), "");
  return {s1, s2};
}

//! On the page as `now` left it: the slider seeks, the frame buttons step to the neighbouring kept frames, the
//! link button puts the moment in the address, hovering a sheep names it with its clearance.
void expect_controls_work(herd_test::Browser& b, const json& result) {
  const double t = 0.5 * t_end(result);
  const json at_slider = b.eval("(() => { const s = document.getElementById('herd-slider'); s.value = '" +
                                std::to_string(t) + "'; s.dispatchEvent(new Event('input')); return herdView.state(); })()");
  EXPECT_NEAR(at_slider["t"].get<double>(), t, 1e-6) << "the slider did not seek";
  const json times = b.eval("herdView.times");
  const json stepped = b.eval("document.getElementById('herd-fwd').click(); herdView.state()");
  const auto next = std::upper_bound(times.begin(), times.end(), t, [](double v, const json& e) { return v < e.get<double>(); });
  ASSERT_NE(next, times.end());
  EXPECT_NEAR(stepped["t"].get<double>(), next->get<double>(), 1e-9) << "frame > is not the next kept frame";
  const json back = b.eval("document.getElementById('herd-back').click(); document.getElementById('herd-back').click(); herdView.state()");
  EXPECT_NEAR(back["t"].get<double>(), (next - 2)->get<double>(), 1e-9) << "< frame twice";
  const std::string hash = b.eval("document.getElementById('herd-link').click(); location.hash").get<std::string>();
  ASSERT_EQ(hash.rfind("#t=", 0), 0u) << hash;
  EXPECT_NEAR(std::stod(hash.substr(3)), back["t"].get<double>(), 0.005) << hash;
  // Hover the first sheep where the page draws it (page pixels = viewport pixels: the page is not scrolled).
  const json& px = back["px"]["herd"][0];
  const std::string tip = b.eval("(() => { document.getElementById('herd-map').dispatchEvent(new MouseEvent('mousemove', "
                                 "{clientX: " + px[0].dump() + ", clientY: " + px[1].dump() + ", bubbles: true})); "
                                 "return document.getElementById('herd-tip').textContent; })()").get<std::string>();
  EXPECT_EQ(tip.rfind("sheep 0 at (", 0), 0u) << tip;
  EXPECT_NE(tip.find("clearance"), std::string::npos) << tip;
}

//! The data the page's script reads.
json page_data(const std::string& html) {
  const std::string text = slurp(html), tag = "<script id=\"herd-data\" type=\"application/json\">";
  const auto a = text.find(tag) + tag.size();
  std::string s = text.substr(a, text.find("</script>", a) - a);
  for (auto p = s.find("<\\/"); p != std::string::npos; p = s.find("<\\/", p)) s.erase(p + 1, 1);
  return json::parse(s);
}

#define NEED(tool)                                                            \
  if (!have(tool)) GTEST_SKIP() << #tool " was not found at configure time " \
                                           "(install it: scripts/deps.sh)"

// ---- tests ---------------------------------------------------------------------------------------------------

TEST(ViewPage, PlannedTwoDimensionalRunIsShownWhereTheResultSaysAndIsDeterministic) {
  NEED(HERD_CHROMIUM);
  const std::string dir = test_dir();
  const DirGuard guard{dir};
  const std::string res = shared_run("run", "depot-crossing");
  const json result = json::parse(slurp(res));
  const auto t0 = std::chrono::steady_clock::now();
  Proc p = herd("view '" + res + "' -o run.html", dir);
  ASSERT_EQ(p.code, 0) << p.err;
  RecordProperty("depot_view_seconds", std::to_string(seconds_since(t0)));
  RecordProperty("depot_html_bytes", std::to_string(fs::file_size(dir + "/run.html")));
  EXPECT_EQ(p.err, "");
  p = herd("view '" + res + "' -o again.html", dir);
  EXPECT_EQ(slurp(dir + "/run.html"), slurp(dir + "/again.html")) << "same result, different bytes";
  const json d = page_data(dir + "/run.html");
  EXPECT_EQ(d["views"][0]["name"], "map");
  EXPECT_NE(slurp(dir + "/run.html").find("id=\"herd-img-map\""), std::string::npos) << "map image missing";
  herd_test::Browser browser(HERD_CHROMIUM, dir);
  const double t1 = std::round(0.2 * t_end(result) * 100.0) / 100.0;
  expect_herd_moves_on_screen(browser, dir + "/run.html", result, dir, t1, 0.7 * t_end(result));
  expect_controls_work(browser, result);
}

TEST(ViewPage, ThreeDimensionalRunTurnsIntoAProjectionWithVoxels) {
  NEED(HERD_CHROMIUM);
  const std::string dir = test_dir();
  const DirGuard guard{dir};
  const std::string res = shared_run("run", "columns3d");
  const json result = json::parse(slurp(res));
  ASSERT_TRUE(result.contains("simulation")) << result.dump().substr(0, 400);
  Proc p = herd("view '" + res + "' -o run3d.html", dir);
  ASSERT_EQ(p.code, 0) << p.err;
  RecordProperty("columns3d_html_bytes", std::to_string(fs::file_size(dir + "/run3d.html")));
  const json d = page_data(dir + "/run3d.html");
  EXPECT_EQ(d["dim"], 3);
  ASSERT_TRUE(d["voxels"].is_object());
  EXPECT_GT(d["voxels"]["ijk"].size(), 0u) << "no obstacle voxels in the 3-D view";
  EXPECT_LE(d["voxels"]["ijk"].size() / 3, 40000u);
  EXPECT_EQ(d["views"].size(), 2u);  // top and side projections as the fallback
  herd_test::Browser browser(HERD_CHROMIUM, dir);
  const auto states =
      expect_herd_moves_on_screen(browser, dir + "/run3d.html", result, dir, 0.3 * t_end(result), 0.7 * t_end(result));
  EXPECT_EQ(states[0].state["mode"], "3d");
}

TEST(ViewPage, BatchShowsItsChartsAndReRunsTheChosenTrial) {
  NEED(HERD_CHROMIUM);
  const std::string dir = test_dir();
  const DirGuard guard{dir};
  Proc p = herd(std::string("batch '") + HERD_DATA_DIR + "/scenarios/fig5.json' -n 3 -j 1 -q -o b.jsonl", dir);
  ASSERT_EQ(p.code, 0) << p.err;
  p = herd("view b.jsonl --trial 2 -o b.html", dir);
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_EQ(p.err, "") << "the re-run should reproduce its line";
  const std::string html = slurp(dir + "/b.html");
  EXPECT_NE(html.find("<svg"), std::string::npos) << "batch charts missing";
  EXPECT_NE(html.find("Re-run below: trial 2"), std::string::npos);
  // The re-run ends where the trial's line says: the herd centre's final distance to the goal.
  json line, header;
  std::istringstream in(slurp(dir + "/b.jsonl"));
  for (std::string l; std::getline(in, l);) {
    const json j = json::parse(l);
    if (j.contains("schema")) header = j;
    else if (j["trial"] == 2) line = j;
  }
  ASSERT_TRUE(line.is_object());
  // Its animation: the trial's scenario (header scenario, the line's seed) run on its own gives what the page
  // shows, and the page ends where the trial's line says (the herd centre's final distance to the goal).
  json sc = header["scenario"];
  sc["simulation"]["seed"] = line["seed"];
  sc["simulation"]["record_trajectory"] = true;
  write(dir + "/trial-scenario.json", sc.dump());
  p = herd("run trial-scenario.json -o trial.json", dir);
  ASSERT_LE(p.code, 1) << p.err;
  const json trial = json::parse(slurp(dir + "/trial.json"));
  herd_test::Browser browser(HERD_CHROMIUM, dir);
  const auto states = expect_herd_moves_on_screen(browser, dir + "/b.html", trial, dir, 0.3 * t_end(trial), 1e6);
  const json& herd_end = states[1].state["herd"];
  const json& goal = header["scenario"]["goal"]["position"];
  double cx = 0, cy = 0;
  for (const auto& q : herd_end) cx += q[0].get<double>() / herd_end.size(), cy += q[1].get<double>() / herd_end.size();
  EXPECT_NEAR(std::hypot(cx - goal[0].get<double>(), cy - goal[1].get<double>()), line["final_goal_distance"].get<double>(),
              5e-3);
  // Worst and best are trials of the file.
  EXPECT_EQ(herd("view b.jsonl --trial best -o best.html", dir).code, 0);
  EXPECT_EQ(herd("view b.jsonl -o worst.html", dir).code, 0);
}

//! A long warehouse run, hand-made: 20000 samples of 1 sheep and 4 herders on the 1006 x 1674 cell map.
json long_warehouse_result(const std::string& dir) {
  json r = json::parse(slurp(shared_run("simulate", "fig5")));
  r["scenario_file"] = dir + "/scenario.json";
  r["scenario"]["map"] = {{"file", std::string(HERD_DATA_DIR) + "/maps/warehouse.yaml"}, {"unknown", "obstacle"}};
  r["scenario"]["goal"]["position"] = {3.0, 2.5};
  r["scenario"]["herd"] = {{"positions", {{-5.5, -18.0}}}, {"body_radius", 0.0}};
  r["scenario"]["herders"] = {
      {"count", 4}, {"positions", {{-6.1, -18.0}, {-4.9, -18.0}, {-5.5, -18.6}, {-5.5, -17.4}}}, {"body_radius", 0.1}};
  r["plan"] = {{"status", "skipped"}, {"reason", "test"}, {"waypoints", {{-5.5, -18.0}, {-5.0, -5.0}, {3.0, 2.5}}}};
  json t = json::array(), h = json::array(), hs = json::array();
  for (int k = 0; k < 20000; ++k) {
    const double s = k / 20000.0, x = -5.5 + 0.5 * s, y = -18.0 + 8.0 * s;
    t.push_back(0.1 * k);
    h.push_back({{x, y}});
    hs.push_back({{x - 0.6, y}, {x + 0.6, y}, {x, y - 0.6}, {x, y + 0.6}});
  }
  r["simulation"]["trajectory"] = {{"sample_interval", 0.1}, {"t", t}, {"herd", h}, {"herders", hs}};
  return r;
}

TEST(ViewPage, WarehousePageStaysSmallAndNoRequestLeavesTheFile) {
  NEED(HERD_CHROMIUM);
  const std::string dir = test_dir();
  const DirGuard guard{dir};
  write(dir + "/wh.json", long_warehouse_result(dir).dump());
  const auto t0 = std::chrono::steady_clock::now();
  const Proc p = herd("view wh.json -o wh.html", dir);
  ASSERT_EQ(p.code, 0) << p.err;
  RecordProperty("warehouse_view_seconds", std::to_string(seconds_since(t0)));
  const auto size = fs::file_size(dir + "/wh.html");
  RecordProperty("warehouse_html_bytes", std::to_string(size));
  EXPECT_LT(size, 1024u * 1024u) << "docs/viewer.md promises under 1 MiB";
  const json d = page_data(dir + "/wh.html");
  EXPECT_EQ(d["samples"], 20000);
  EXPECT_EQ(d["t"].size(), 1500u) << "decimated to --max-frames";
  // Nothing outside the file: every src is data:, the policy forbids the rest, and Chromium's net log shows
  // no request from the page (browser-internal requests have no origin; the page's would be "null", file://).
  const std::string html = slurp(dir + "/wh.html");
  for (auto a = html.find(" src=\""); a != std::string::npos; a = html.find(" src=\"", a + 1))
    EXPECT_EQ(html.compare(a + 6, 5, "data:"), 0) << html.substr(a, 60);
  EXPECT_NE(html.find("default-src 'none'"), std::string::npos);
  // Opened without #t=: at the start.
  {
    herd_test::Browser browser(HERD_CHROMIUM, dir, {"--log-net-log=" + dir + "/net.json"});
    const PageState s = page_state(browser, dir + "/wh.html", -1.0, dir);
    EXPECT_EQ(s.state["t"], 0.0);
    EXPECT_EQ(s.errors, "");
    EXPECT_EQ(console_lines(s.log), "");
    EXPECT_EQ(browser.console(), "");
  }
  const std::string net = slurp(dir + "/net.json");
  ASSERT_FALSE(net.empty()) << "no net log";
  EXPECT_EQ(net.find("\"initiator\":\"null\""), std::string::npos) << "the page made a request";
  EXPECT_EQ(net.find("\"initiator\":\"file"), std::string::npos) << "the page made a request";
  // The check sees requests: a page that makes one is caught.
  fs::create_directories(dir + "/leak");
  write(dir + "/leak.html", "<!DOCTYPE html><html><body><img src=\"http://example.com/x.png\"></body></html>");
  {
    herd_test::Browser browser(HERD_CHROMIUM, dir + "/leak", {"--log-net-log=" + dir + "/leak.json"});
    browser.open(file_url(dir + "/leak.html", -1));
  }
  EXPECT_NE(slurp(dir + "/leak.json").find("\"initiator\":\"null\""), std::string::npos);
}

void expect_refused(const Proc& p, const std::string& what, const std::string& rule, const std::string& output);

// ---- hostile input -------------------------------------------------------------------------------------------

//! Markup that would run script if any part of it reached the page unescaped: it sets window.herdPwned.
const std::string kPoison =
    "<!--<script>x</script><script>window.herdPwned=1</script><img src=x onerror=\"window.herdPwned=2\">"
    "\"'><svg onload=\"window.herdPwned=3\"></svg>]]><style>body{display:none}</style>";

//! The page opened: no script of the input ran, the page's own script ran under its policy (the state reads
//! back), the title and heading show the poison as text, nothing is blanked, no policy violation is logged.
void expect_inert(herd_test::Browser& b, const std::string& html, const std::string& dir) {
  const PageState s = page_state(b, html, -1.0, dir);
  EXPECT_TRUE(b.eval("typeof window.herdPwned === 'undefined'").get<bool>()) << "a script of the input ran";
  EXPECT_TRUE(s.state.is_object()) << "the page's own script did not run";
  EXPECT_NE(b.eval("document.title").get<std::string>().find(kPoison), std::string::npos) << "the title is not the name";
  EXPECT_NE(b.eval("document.querySelector('h1').textContent").get<std::string>().find(kPoison), std::string::npos);
  EXPECT_EQ(b.eval("document.querySelectorAll('script').length").get<int>(), 2) << "an element of the input was parsed";
  EXPECT_EQ(b.eval("document.querySelectorAll('img[onerror], svg[onload], body style').length").get<int>(), 0);
  EXPECT_TRUE(b.eval("getComputedStyle(document.body).display !== 'none'").get<bool>());
  EXPECT_EQ(s.errors, "");
  EXPECT_EQ(console_lines(s.log), "");
}

TEST(ViewHostile, PoisonedNamesStatusAndParametersNeverRunScript) {
  NEED(HERD_CHROMIUM);
  const std::string dir = test_dir();
  const DirGuard guard{dir};
  // A result whose scenario is named with the poison.
  json r = json::parse(slurp(shared_run("simulate", "fig5")));
  r["scenario"]["name"] = kPoison;
  write(dir + "/poison.json", r.dump());
  Proc p = herd("view poison.json -o result.html", dir);
  ASSERT_EQ(p.code, 0) << p.err;
  // A batch whose header, trial status and parameters carry it (the re-run takes the name from the parameters).
  p = herd(std::string("batch '") + HERD_DATA_DIR + "/scenarios/fig5.json' -n 1 -q -o b.jsonl", dir);
  ASSERT_EQ(p.code, 0) << p.err;
  std::istringstream in(slurp(dir + "/b.jsonl"));
  std::string text;
  for (std::string l; std::getline(in, l);) {
    json j = json::parse(l);
    if (j.contains("schema")) {
      j["scenario"]["name"] = kPoison;
      j["fingerprint"] = herd::mission::scenario_fingerprint(j["scenario"]);
    } else j["status"] = kPoison, j["parameters"] = {{"name", kPoison}};
    text += j.dump() + "\n";
  }
  write(dir + "/poison.jsonl", text);
  p = herd("view poison.jsonl --trial 0 -o batch.html", dir);
  ASSERT_EQ(p.code, 0) << p.err;
  const std::string page = slurp(dir + "/batch.html");
  EXPECT_EQ(page.find("'unsafe-inline'"), std::string::npos);
  EXPECT_NE(page.find("script-src 'sha256-"), std::string::npos);
  // The same page with a script, a handler and a style planted in it: the policy stops all three.
  std::string planted = page;
  planted.insert(planted.find("<body>") + 6, "<script>window.herdPwned=4</script><img src=x onerror=\"window.herdPwned=5\">"
                                             "<style>body{display:none}</style>");
  write(dir + "/planted.html", planted);
  herd_test::Browser browser(HERD_CHROMIUM, dir);
  expect_inert(browser, dir + "/result.html", dir);
  expect_inert(browser, dir + "/batch.html", dir);
  browser.open(file_url(dir + "/planted.html", -1));
  EXPECT_TRUE(browser.eval("typeof window.herdPwned === 'undefined'").get<bool>()) << "the policy let a script run";
  EXPECT_TRUE(browser.eval("getComputedStyle(document.body).display !== 'none'").get<bool>()) << "a planted style applied";
  EXPECT_TRUE(browser.eval("herdView.state()").is_object()) << "the page's own script is blocked";
}

TEST(ViewHostile, ATrialThatIsNotAnIntegerIsRefused) {
  const std::string dir = test_dir();
  const DirGuard guard{dir};
  Proc p = herd(std::string("batch '") + HERD_DATA_DIR + "/scenarios/fig5.json' -n 1 -q -o b.jsonl", dir);
  ASSERT_EQ(p.code, 0) << p.err;
  const std::string text = slurp(dir + "/b.jsonl");
  const auto nl = text.find('\n');
  json line = json::parse(text.substr(nl + 1));
  line["trial"] = "<img src=x onerror=alert(1)>";
  line["status"] = "timeout";
  write(dir + "/bad.jsonl", text.substr(0, nl + 1) + line.dump() + "\n");
  for (const char* which : {"worst", "best", "0"})
    expect_refused(herd(std::string("view bad.jsonl --trial ") + which + " -o out.html", dir), "bad.jsonl:2",
                   "key 'trial': must be a non-negative integer", dir + "/out.html");
  expect_refused(herd("view b.jsonl --trial '<b>' -o out.html", dir), "--trial", "must be a trial index",
                 dir + "/out.html");
  // A header whose scenario was edited after the batch: its trials ran another scenario.
  json header = json::parse(text.substr(0, nl));
  header["scenario"]["controller"]["gain"] = 7.0;
  write(dir + "/edited.jsonl", header.dump() + "\n" + text.substr(nl + 1));
  expect_refused(herd("view edited.jsonl -o out.html", dir), "edited.jsonl:1",
                 "key 'fingerprint': is not the fingerprint of the header's scenario", dir + "/out.html");
}

// ---- video ---------------------------------------------------------------------------------------------------

json ffprobe(const std::string& video, const std::string& dir) {
  const Proc p = sh(std::string("'") + HERD_FFPROBE + "' -v error -count_frames -select_streams v:0 -show_entries "
                        "stream=nb_read_frames,width,height -of json '" + video + "'",
                    dir);
  EXPECT_EQ(p.code, 0) << p.err;
  return json::parse(p.out)["streams"][0];
}

//! Frame k of a video as a PNG image.
Image frame(const std::string& video, std::size_t k, const std::string& dir) {
  const Proc p = sh(std::string("'") + HERD_FFMPEG + "' -v error -i '" + video + "' -vf 'select=eq(n\\," +
                        std::to_string(k) + ")' -frames:v 1 -y frame.png",
                    dir);
  EXPECT_EQ(p.code, 0) << p.err;
  return read_png(dir + "/frame.png");
}

TEST(Video, Mp4HasTheFramesOfItsDurationAndShowsTheHerdWhereTheTrajectorySays) {
  NEED(HERD_FFMPEG);
  NEED(HERD_FFPROBE);
  const std::string dir = test_dir();
  const DirGuard guard{dir};
  const std::string res = shared_run("run", "depot-crossing");
  const json rj = json::parse(slurp(res));
  const auto result = herd::mission::result_from_json(rj, res);
  const auto t0 = std::chrono::steady_clock::now();
  const Proc p = herd("render '" + res + "' --video run.mp4", dir);
  ASSERT_EQ(p.code, 0) << p.err;
  RecordProperty("depot_mp4_seconds", std::to_string(seconds_since(t0)));
  // Defaults: 10x speed-up at 25 frames per second.
  const double span = t_end(rj) - rj["simulation"]["trajectory"]["t"][0].get<double>();
  const auto frames = static_cast<std::size_t>(std::floor(span / 10.0 * 25.0 + 1e-9)) + 1;
  const herd::render::VideoPlan plan = herd::render::plan_video(result, res, {});
  EXPECT_EQ(plan.frames, frames);
  const json info = ffprobe(dir + "/run.mp4", dir);
  EXPECT_EQ(std::stoul(info["nb_read_frames"].get<std::string>()), frames);
  EXPECT_EQ(info["width"], 960);
  EXPECT_EQ(info["height"], plan.height);
  // The middle frame: the sheep at their place at that frame's time (colours survive H.264 only roughly).
  const std::size_t k = frames / 2;
  const Image im = frame(dir + "/run.mp4", k, dir);
  ASSERT_EQ(im.width, 960);
  const double t = plan.t0 + k * plan.speedup / plan.fps;
  std::size_t seen = 0;
  const auto herd_now = at_time(rj, "herd", t);
  for (const auto& q : herd_now) {
    const auto px = plan.panel.to_pixel(q[0], q[1]);
    seen += near(im.at(px[0], px[1]), col::kHerd, 45);
  }
  EXPECT_GE(2 * seen, herd_now.size()) << seen << " of " << herd_now.size() << " sheep at frame " << k;
}

TEST(Video, GifKeepsItsSpanFrameRateAndSpeedUp) {
  NEED(HERD_FFMPEG);
  NEED(HERD_FFPROBE);
  const std::string dir = test_dir();
  const DirGuard guard{dir};
  const std::string res = shared_run("simulate", "fig5");
  const Proc p = herd("render '" + res + "' --video run.gif --fps 5 --speedup 20 --span 10:30 --width 320", dir);
  ASSERT_EQ(p.code, 0) << p.err;
  const double end = std::min(30.0, t_end(json::parse(slurp(res))));  // the span is clamped to the run
  const json info = ffprobe(dir + "/run.gif", dir);
  EXPECT_EQ(std::stoul(info["nb_read_frames"].get<std::string>()),
            static_cast<std::size_t>(std::floor((end - 10.0) / 20.0 * 5.0 + 1e-9)) + 1);
  EXPECT_EQ(info["width"], 320);
}

//! ffmpeg writes into a private folder (mkdtemp, mode 0700) under $TMPDIR, gone after a success, an error, Ctrl-C
//! and SIGTERM; a video of more frames than the cap is refused before any is drawn.
TEST(Video, TemporaryFilesArePrivateAndRemovedOnEveryExit) {
  NEED(HERD_FFMPEG);
  const std::string dir = test_dir();
  const DirGuard guard{dir};
  fs::create_directories(dir + "/tmp");
  const std::string res = shared_run("run", "depot-crossing");
  const auto tmp_empty = [&] { return fs::is_empty(dir + "/tmp"); };
  const std::string env = "TMPDIR='" + dir + "/tmp' '" + HERD_EXE + "' render '" + res + "' --video ";
  Proc p = sh(env + "ok.gif --width 64 --fps 2 --speedup 50", dir);
  EXPECT_EQ(p.code, 0) << p.err;
  EXPECT_TRUE(fs::exists(dir + "/ok.gif"));
  EXPECT_TRUE(tmp_empty());
  p = sh(env + "cap.mp4 --speedup 1e-9", dir);
  expect_refused(p, "--speedup", "more than the limit of 90000", dir + "/cap.mp4");
  EXPECT_TRUE(tmp_empty());
  for (const char* sig : {"INT", "TERM"}) {
    SCOPED_TRACE(sig);
    // Started in the background, signalled once its folder exists (the folder's mode printed first).
    p = sh("{ " + env + "slow.mp4 --width 64 --speedup 0.1 & pid=$!; for i in $(seq 1 400); do "
                 "d=$(ls -d tmp/herd-video-* 2>/dev/null) && [ -n \"$d\" ] && break; sleep 0.02; done; "
                 "stat -c %a $d; sleep 0.3; kill -" + std::string(sig) + " $pid; wait $pid; echo exit $?; }",
           dir);
    EXPECT_NE(p.out.find("700\nexit 130"), std::string::npos) << p.out << p.err;
    EXPECT_NE(p.err.find("interrupted"), std::string::npos) << p.err;
    EXPECT_FALSE(fs::exists(dir + "/slow.mp4"));
    EXPECT_TRUE(tmp_empty());
  }
}

// ---- bad input -----------------------------------------------------------------------------------------------

//! Exit 2, one line on stderr naming `what` and containing `rule`, and no output file.
void expect_refused(const Proc& p, const std::string& what, const std::string& rule, const std::string& output) {
  EXPECT_EQ(p.code, 2) << p.err;
  EXPECT_EQ(std::count(p.err.begin(), p.err.end(), '\n'), 1) << p.err;
  EXPECT_NE(p.err.find(what), std::string::npos) << p.err;
  EXPECT_NE(p.err.find(rule), std::string::npos) << p.err;
  EXPECT_FALSE(fs::exists(output)) << output << " was written";
}

TEST(ViewErrors, BadInputIsNamedAndNothingIsWritten) {
  const std::string dir = test_dir();
  const DirGuard guard{dir};
  write(dir + "/broken.json", "{\"schema\": \"herd.result/1\", ");
  expect_refused(herd("view broken.json -o out.html", dir), "broken.json", "malformed JSON", dir + "/out.html");
  expect_refused(herd("view missing.json -o out.html", dir), "missing.json", "", dir + "/out.html");
  json r = json::parse(slurp(shared_run("simulate", "fig5")));
  r["simulation"]["trajectory"]["herd"].erase(0);
  write(dir + "/short.json", r.dump());
  expect_refused(herd("view short.json -o out.html", dir), "short.json", "herd", dir + "/out.html");
  Proc p = herd(std::string("batch '") + HERD_DATA_DIR + "/scenarios/fig5.json' -n 1 -q -o b.jsonl", dir);
  ASSERT_EQ(p.code, 0) << p.err;
  expect_refused(herd("view b.jsonl --trial 7 -o out.html", dir), "b.jsonl", "no trial 7", dir + "/out.html");
  const std::string res = shared_run("simulate", "fig5");
  expect_refused(herd("render '" + res + "' --video out.avi", dir), "out.avi", ".mp4 or .gif", dir + "/out.avi");
  expect_refused(herd("render '" + res + "' --video out.mp4 --fps -1", dir), "--fps", "must be", dir + "/out.mp4");
  expect_refused(herd("render '" + res + "' --video out.mp4 --span 50:10", dir), "--span", "before", dir + "/out.mp4");
  expect_refused(herd("render '" + res + "' --video out.mp4 --span 5000:", dir), "--span", "misses", dir + "/out.mp4");
}

}  // namespace
