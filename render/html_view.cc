// herd view: a result (or a batch's chosen trial, re-run) as one self-contained animated HTML page.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <sstream>

#include "herd/core/error.h"
#include "herd/mission/batch.h"
#include "herd/mission/io.h"
#include "herd/mission/records.h"
#include "herd/mission/run.h"
#include "render/batch_data.h"
#include "render/html.h"
#include "render/map_layers.h"
#include "render/run_view.h"
#include "render/svg_writer.h"
#include "herd/render/view.h"
#include "herd/render/view_assets.h"  // generated: kViewJs, kViewCss (render/viewer/)
#include "render/view_data.h"

namespace herd::render {
namespace fs = std::filesystem;
using nlohmann::json;
using namespace detail;

namespace {

using H = Html;

std::string summary_line(const RunView& r) {
  std::string s = "simulation: " + (r.has_sim ? (r.sim_status.empty() ? std::string("?") : r.sim_status) : "none");
  if (r.time_to_goal) s += ", time to goal " + fixed(*r.time_to_goal, 2) + " s";
  if (r.final_goal_distance) s += ", final goal distance " + fixed(*r.final_goal_distance, 3) + " m";
  if (r.clear_herd) s += ", min clearance herd " + fixed(*r.clear_herd, 3) + " m";
  if (r.clear_herders) s += " / herders " + fixed(*r.clear_herders, 3) + " m";
  s += "; plan: " + (r.plan_status.empty() ? std::string("-") : r.plan_status);
  if (r.plan_length) s += ", length " + fixed(*r.plan_length, 2) + " m";
  if (!r.replans.empty()) s += "; " + std::to_string(r.replans.size()) + " replan(s)";
  return s;
}

//! The speed that plays the run in about 30 s, from the menu's values.
double default_speed(const RunView& r) {
  const double span = r.t.size() > 1 ? r.t.back() - r.t.front() : 1.0;
  double best = 1.0;
  for (double s : {0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0})
    if (std::abs(std::log(span / 30.0 / s)) < std::abs(std::log(span / 30.0 / best))) best = s;
  return best;
}

Html controls(const RunView& r) {
  Html speeds;
  const double d = default_speed(r);
  for (double s : {0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0})
    speeds += H::literal("<option value=\"{}\"{}>{}&#215;</option>")
                  .fill({H::text(num(s, 2)), s == d ? H::literal(" selected") : H(), H::text(num(s, 2))});
  return H::literal("<div class=\"herd-controls\"><button id=\"herd-play\">play</button>"
                    "<button id=\"herd-back\" title=\"previous frame (left arrow)\">&#9664; frame</button>"
                    "<button id=\"herd-fwd\" title=\"next frame (right arrow)\">frame &#9654;</button>"
                    "<input id=\"herd-slider\" type=\"range\" aria-label=\"time\"><span id=\"herd-time\"></span>"
                    "<label>speed <select id=\"herd-speed\">{}</select></label>"
                    "<select id=\"herd-mode\" aria-label=\"view\"></select>"
                    "<button id=\"herd-link\" title=\"put this moment in the address (#t=SECONDS)\">link to this "
                    "moment</button></div>\n")
      .fill({speeds});
}

//! The colour key; the dots are SVG circles (presentation attributes: the page's policy allows no inline style).
Html legend() {
  Html items;
  const std::pair<const RenderColor*, const char*> entries[] = {
      {&render_colors::kHerd, "sheep"},         {&render_colors::kHerders, "herders"},
      {&render_colors::kOffset, "offset point (cross)"}, {&render_colors::kRoute, "route, replans (diamonds), collisions (crosses)"},
      {&render_colors::kCorridor, "corridor (footprint)"}, {&render_colors::kGoal, "goal"}};
  for (const auto& [c, label] : entries)
    items += H::literal("<span><svg width=\"12\" height=\"12\"><circle cx=\"6\" cy=\"6\" r=\"6\" fill=\"{}\"/></svg>{}</span>")
                 .fill({H::text(c->hex), H::text(label)});
  return H::literal("<div class=\"herd-legend\">{}</div>\n").fill({items});
}

//! Canvas size: 900 px wide, the height from the framed region's aspect (3-D: fixed).
int canvas_height(const RunView& r, const json& data) {
  if (r.dim == 3) return 640;
  const auto& lo = data["extent"]["lo"];
  const auto& hi = data["extent"]["hi"];
  const double aspect = (hi[1].get<double>() - lo[1].get<double>()) / (hi[0].get<double>() - lo[0].get<double>());
  return static_cast<int>(std::clamp(std::round(900.0 * aspect), 300.0, 760.0));
}

Html run_section(const RunView& r, const MapData& map, const ViewOptions& opt, const std::string& title) {
  std::vector<ViewImage> images;
  const json data = view_data(r, map, opt, &images);
  const std::size_t rows = data["series"].size();
  const std::string map_name =
      map.loaded ? fs::path(map.path).filename().string() : r.map_file.empty() ? "none" : "not found";
  Html s = H::literal("<h1>{} ({}-D)</h1>\n<p class=\"herd-summary\">{}</p>\n"
                      "<p class=\"herd-note\">{} samples shown as {} frames (linear between them); map: {}</p>\n")
               .fill({H::text(title), H::number(r.dim), H::text(summary_line(r)),
                      H::number(static_cast<long long>(r.t.size())), H::number(static_cast<long long>(data["t"].size())),
                      H::text(map_name)});
  s += controls(r);
  s += H::literal("<canvas id=\"herd-map\" width=\"900\" height=\"{}\"></canvas>\n").fill({H::number(canvas_height(r, data))});
  s += legend();
  s += H::literal("<canvas id=\"herd-chart\" width=\"900\" height=\"{}\"></canvas>\n<div id=\"herd-tip\"></div>\n")
           .fill({H::number(static_cast<long long>(std::max<std::size_t>(rows, 1) * 64))});
  for (const auto& im : images)
    s += H::literal("<img id=\"herd-img-{}\" class=\"herd-hidden\" alt=\"\" src=\"{}\">\n")
             .fill({H::text(im.name), H::text(im.data_uri)});
  s += H::literal("<pre id=\"herd-state\" class=\"herd-hidden\"></pre><pre id=\"herd-errors\" class=\"herd-hidden\"></pre>\n"
                  "<script id=\"herd-data\" type=\"application/json\">{}</script>\n<script>{}</script>\n")
           .fill({script_json_text(data.dump(-1, ' ', false, json::error_handler_t::replace)), H::trusted(kViewJs)});
  return s;
}

//! The page: its policy allows exactly the page's own script and style (by hash), images from data: and nothing
//! else (no inline handler, no injected element, no request).
Html page(const std::string& title, const Html& body) {
  const std::string policy = "default-src 'none'; script-src " + csp_hash(kViewJs) + "; style-src " +
                             csp_hash(kViewCss) + "; img-src data:; base-uri 'none'; form-action 'none'";
  return H::literal("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
                    "<meta http-equiv=\"Content-Security-Policy\" content=\"{}\">\n<title>herd view: {}</title>\n"
                    "<style>{}</style>\n</head>\n<body>\n{}</body>\n</html>\n")
      .fill({H::trusted(policy), H::text(title), H::trusted(kViewCss), body});  // policy: constants and base64
}

ViewPage result_page(const RunView& r, const std::string& source, const ViewOptions& opt, const Html& head) {
  ViewPage out;
  MapData map;
  RenderOptions ro;
  ro.map_path = opt.map_path;
  map = load_map(r, source, ro, run_slabs(r, ro), [&](const std::string& w) { out.warnings.push_back(w); });
  const std::string title = r.name.empty() ? fs::path(source).filename().string() : r.name;
  out.html = page(title, head + run_section(r, map, opt, title)).str();
  return out;
}

}  // namespace

ViewPage view_result_html(const mission::Result& result, const std::string& source, const ViewOptions& opt) {
  return result_page(make_run_view(result), source, opt, Html());
}

// ---------------------------------------------------------------------------------------------------------------
// Batches: the charts, then one trial re-run

namespace {

bool is_header(const json& l) {
  return l.is_object() && l.contains("schema") && l["schema"].is_string() &&
         l["schema"].get<std::string>().rfind("herd.batch/", 0) == 0;
}

//! `--trial`: worst, best or a trial index (digits only).
void check_trial_option(const std::string& which) {
  const bool digits = !which.empty() && which.size() <= 18 &&
                      std::all_of(which.begin(), which.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (which != "worst" && which != "best" && !digits)
    throw InputError("herd view", "--trial", "must be a trial index (a non-negative integer), worst or best");
}

//! A line's key read as a type: exit 2 naming FILE:LINE and the key otherwise.
void require(bool ok, const std::string& path, std::size_t line, const char* key, const char* rule) {
  if (!ok) throw InputError(path + ":" + std::to_string(line), key, rule);
}

//! The header, typed (mission::BatchHeader; its keys were checked with the lines), whose fingerprint must be its
//! scenario's (an edited header would re-run another scenario than the one its trials ran).
mission::BatchHeader read_header(const json& l, const std::string& path, std::size_t line) {
  mission::BatchHeader h = mission::batch_header_from_json(l, path + ":" + std::to_string(line));
  require(h.fingerprint == mission::scenario_fingerprint(h.scenario), path, line, "fingerprint",
          "is not the fingerprint of the header's scenario (was the file edited?)");
  return h;
}

//! The trial line chosen: by index, or the worst (a failure farthest from the goal, else the slowest success),
//! or the best (the fastest success, else the failure nearest to the goal). Sets `why`.
const mission::TrialRecord& choose_trial(const std::vector<mission::TrialRecord>& trials, const std::string& which,
                                         const std::string& path, std::string* why) {
  if (trials.empty()) throw InputError(path, "trial", "the file has no trial lines to re-run");
  if (which != "worst" && which != "best") {
    for (const mission::TrialRecord& t : trials)
      if (std::to_string(t.trial) == which) {
        *why = "chosen with --trial " + which;
        return t;
      }
    throw InputError(path, "trial", "no trial " + which + " in the file (--trial takes an index, worst or best)");
  }
  // Score: lower is better. Successes by time to goal, failures after every success by final goal distance.
  auto score = [](const mission::TrialRecord& l) {
    const bool ok = l.status == "reached_goal";
    return ok ? l.time_to_goal.value_or(0.0) : 1e12 + l.final_goal_distance.value_or(1e12);
  };
  const auto cmp = [&](const mission::TrialRecord& a, const mission::TrialRecord& b) { return score(a) < score(b); };
  const auto pick = which == "best" ? std::min_element(trials.begin(), trials.end(), cmp)
                                    : std::max_element(trials.begin(), trials.end(), cmp);
  *why = "the " + which + " of " + std::to_string(trials.size()) + " trials (successes ranked by time to goal, " +
         "failures below them by final goal distance)";
  return *pick;
}

//! The header's scenario file: as recorded, else relative to the results file's folder.
std::string scenario_path(const mission::BatchHeader& header, const std::string& path) {
  const std::string& f = header.scenario_file;
  std::error_code ec;
  if (f.empty() || fs::path(f).is_absolute() || fs::exists(f, ec)) return f;
  const fs::path beside = fs::path(path).parent_path() / f;
  return fs::exists(beside, ec) ? beside.string() : f;
}

//! Re-runs the trial: the header's scenario with the trial's seed and parameters, the trajectory recorded.
mission::Result rerun(const mission::BatchHeader& header, const mission::TrialRecord& line, const std::string& path) {
  const json sc = mission::trial_scenario_json(header.scenario, line.parameters, *line.seed, true);
  const mission::Scenario s = mission::parse_scenario(sc, scenario_path(header, path));
  mission::WorldCache worlds;
  return mission::run_mission(s, worlds, {});
}

ViewPage batch_page(const std::string& text, const std::string& path, const ViewOptions& opt) {
  std::vector<std::size_t> numbers;
  const std::vector<json> lines = detail::parse_lines(text, path, nullptr, &numbers);
  std::optional<mission::BatchHeader> header;
  std::vector<mission::TrialRecord> trials;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const json& l = lines[i];
    if (is_header(l)) {
      mission::BatchHeader h = read_header(l, path, numbers[i]);
      if (!header) header = std::move(h);
    } else if (l.is_object() && l.contains("trial")) {
      trials.push_back(mission::trial_record_from_json(l, path + ":" + std::to_string(numbers[i])));
    }
  }
  const RenderedSvg charts = render_batch_svg(lines, path);
  if (!header)
    throw InputError(path, "scenario", "no herd.batch/1 header line with the scenario: the trial cannot be re-run");
  std::string why;
  const mission::TrialRecord& line = choose_trial(trials, opt.trial, path, &why);
  if (!line.seed)
    throw InputError(path + ": trial " + std::to_string(line.trial), "seed", "missing or not a non-negative integer");
  const mission::Result result = rerun(*header, line, path);
  const std::string status = result.simulation ? control::to_string(result.simulation->outcome.status) : "";
  Html head = H::literal("<div class=\"herd-batch\">{}</div>\n").fill({H::trusted(charts.svg.substr(charts.svg.find("<svg")))});
  head += H::literal("<p class=\"herd-summary\">Re-run below: trial {} (seed {}, parameters {}), {}; its line says {}.</p>\n")
              .fill({H::text(std::to_string(line.trial)), H::text(std::to_string(*line.seed)),
                     H::text(line.parameters.dump(-1, ' ', false, json::error_handler_t::replace)), H::text(why),
                     H::text(line.status)});
  ViewPage out = result_page(make_run_view(result), path, opt, head);
  out.warnings.insert(out.warnings.begin(), charts.warnings.begin(), charts.warnings.end());
  if (!status.empty() && status != line.status)
    out.warnings.push_back("the re-run of trial " + std::to_string(line.trial) + " ended " + status +
                           " but its line says " + line.status + " (another build or map?)");
  return out;
}

}  // namespace

ViewPage view_file_html(const std::string& path, const ViewOptions& opt) {
  check_trial_option(opt.trial);
  const std::string text = mission::read_text_file(path, "a result JSON or batch JSONL");
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".jsonl" || ext == ".ndjson") return batch_page(text, path, opt);
  json j;
  try {
    if (mission::json_depth(text) <= mission::kMaxJsonDepth) j = json::parse(text);
    else j = mission::parse_json_text(text, path);  // throws, naming the depth
  } catch (const json::exception& e) {
    throw InputError(path, "", std::string("malformed JSON (") + e.what() + "); a batch needs the .jsonl extension");
  }
  if (is_header(j) || (j.is_object() && j.contains("trial"))) return batch_page(text, path, opt);
  return view_result_html(mission::result_from_json(j, path), path, opt);
}

}  // namespace herd::render
