#include "herd/mission/compare.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "herd/core/error.h"
#include "herd/mission/io.h"
#include "herd/mission/results_file.h"
#include "herd/mission/statistics.h"

namespace herd::mission {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// One cell of the comparison: a scenario with a strategy and a herd model.
struct Cell {
  std::string scenario_name, scenario_file, strategy, model;
  json scenario;
};

const json& need(const json& j, const std::string& key, const std::string& file, bool (json::*is)() const,
                 const char* what) {
  if (!j.contains(key) || !(j.at(key).*is)()) throw InputError(file, key, std::string("must be ") + what);
  return j.at(key);
}

// Removes a dotted key (an override of null: "use the default", e.g. herders.positions when the count changes).
void erase_dotted(json* j, const std::string& dotted) {
  json* cur = j;
  std::size_t start = 0;
  for (std::size_t dot = dotted.find('.'); dot != std::string::npos; dot = dotted.find('.', start)) {
    const std::string part = dotted.substr(start, dot - start);
    if (!cur->is_object() || !cur->contains(part)) return;
    cur = &(*cur)[part];
    start = dot + 1;
  }
  if (cur->is_object()) cur->erase(dotted.substr(start));
}

// The scenario with the strategy and model names and their overrides set (null removes a key).
json cell_scenario(json scenario, const std::string& strategy, const json& s_over, const std::string& model,
                   const json& m_over, const std::string& file) {
  set_dotted(&scenario, "controller.strategy", strategy);
  set_dotted(&scenario, "herd.model", model);
  for (const json* over : {&s_over, &m_over}) {
    if (!over->is_object()) throw InputError(file, strategy + "/" + model, "overrides must be an object of dotted keys");
    for (auto it = over->begin(); it != over->end(); ++it) {
      if (it.value().is_null()) erase_dotted(&scenario, it.key());
      else set_dotted(&scenario, it.key(), it.value());
    }
  }
  return scenario;
}

std::vector<Cell> cells_of(const CompareSpec& spec) {
  const json& e = spec.experiment;
  if (!e.is_object()) throw InputError(spec.file, "", "an experiment must be a JSON object");
  const json& scenarios = need(e, "scenarios", spec.file, &json::is_array, "an array of scenario paths");
  const json& strategies = need(e, "strategies", spec.file, &json::is_object, "an object {name: overrides}");
  const json& models = need(e, "herd_models", spec.file, &json::is_object, "an object {name: overrides}");
  std::vector<Cell> cells;
  for (const json& path : scenarios) {
    if (!path.is_string()) throw InputError(spec.file, "scenarios", "entries must be paths");
    const fs::path p = fs::path(spec.file).parent_path() / path.get<std::string>();
    const json sc = read_scenario_file(p.lexically_normal().string());
    for (auto s = strategies.begin(); s != strategies.end(); ++s)
      for (auto m = models.begin(); m != models.end(); ++m) {
        Cell c{p.stem().string(), p.lexically_normal().string(), s.key(), m.key(), json()};
        c.scenario = cell_scenario(sc, s.key(), s.value(), m.key(), m.value(), spec.file);
        parse_scenario(c.scenario, c.scenario_file);  // every cell is checked before any runs
        cells.push_back(std::move(c));
      }
  }
  return cells;
}

double median(std::vector<double> v) { return v.empty() ? std::nan("") : (std::sort(v.begin(), v.end()), quantile(v, 0.5)); }

json rate(std::size_t k, std::size_t n) {
  const Interval ci = wilson_interval(k, n);
  return {{"successes", k}, {"rate", n ? static_cast<double>(k) / n : 0.0}, {"wilson95", {ci.lo, ci.hi}}};
}

json number_or_null(double v) { return std::isfinite(v) ? json(round6(v)) : json(nullptr); }

// The table row of one cell from its trial lines (in trial order, so that sums do not depend on who ran what).
json row_of(const Cell& c, std::vector<json> lines) {
  std::sort(lines.begin(), lines.end(),
            [](const json& a, const json& b) { return a.value("trial", 0LL) < b.value("trial", 0LL); });
  std::size_t center = 0, all = 0;
  std::vector<double> ttg, dist, spread;
  double clearance = std::numeric_limits<double>::infinity();
  json status = json::object();
  for (const json& l : lines) {
    center += l["held"].value("center", false);
    all += l["held"].value("all", false);
    status[l.value("status", "unknown")] = status.value(l.value("status", "unknown"), 0) + 1;
    if (l.contains("time_to_goal") && l["time_to_goal"].is_number()) ttg.push_back(l["time_to_goal"].get<double>());
    if (l.contains("mean_herder_distance")) dist.push_back(l["mean_herder_distance"].get<double>());
    if (l.contains("max_spread")) spread.push_back(l["max_spread"].get<double>());
    if (l.contains("min_clearance") && l["min_clearance"]["herd"].is_number())
      clearance = std::min(clearance, l["min_clearance"]["herd"].get<double>());
  }
  double mean_dist = 0.0;
  for (double d : dist) mean_dist += d / static_cast<double>(dist.size());
  return {{"scenario", c.scenario_name}, {"strategy", c.strategy}, {"herd_model", c.model}, {"trials", lines.size()},
          {"success_center", rate(center, lines.size())}, {"success_all", rate(all, lines.size())},
          {"status", status}, {"time_to_goal_median", number_or_null(median(ttg))},
          {"herder_distance_mean", dist.empty() ? json(nullptr) : json(round6(mean_dist))},
          {"max_spread_median", number_or_null(median(spread))}, {"min_clearance_herd", number_or_null(clearance)}};
}

// Merges the shard files of a cell (DIR/CELL.shard-*.jsonl, from `--shard` runs) into its results file.
void gather_shards(const fs::path& dir, const std::string& cell, const std::string& out) {
  std::vector<std::string> inputs;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(cell + ".shard-", 0) == 0 && e.path().extension() == ".jsonl") inputs.push_back(e.path().string());
  }
  if (inputs.empty()) return;
  std::sort(inputs.begin(), inputs.end());
  if (fs::exists(out)) inputs.insert(inputs.begin(), out);
  merge_results(inputs, out);
}

}  // namespace

json run_compare(const CompareSpec& spec, WorldCache& worlds, const BatchControl& control) {
  const std::vector<Cell> cells = cells_of(spec);
  const int trials = spec.trials > 0 ? spec.trials : spec.experiment.value("trials", 10);
  if (trials < 1) throw InputError(spec.file, "trials", "must be >= 1");
  std::error_code ec;
  fs::create_directories(spec.dir, ec);
  if (!fs::is_directory(spec.dir)) throw InputError(spec.dir, "", "cannot create the output folder");
  const bool sharded = spec.shard.count > 1;
  json table = {{"schema", "herd.compare/1"}, {"experiment", spec.experiment.value("name", fs::path(spec.file).stem().string())},
                {"trials", trials}, {"rows", json::array()}};
  for (const Cell& c : cells) {
    BatchSpec b;
    b.scenario = c.scenario;
    b.scenario_file = c.scenario_file;
    b.trials = trials;
    b.success_flags = true;
    b.shard = spec.shard;
    const std::string cell = c.scenario_name + "--" + c.strategy + "--" + c.model;
    const std::string share = sharded ? ".shard-" + std::to_string(spec.shard.index) + "-of-" + std::to_string(spec.shard.count) : "";
    const std::string out = (fs::path(spec.dir) / (cell + share + ".jsonl")).string();
    if (!sharded) gather_shards(spec.dir, cell, out);
    JsonlFileSink sink(out);
    const BatchReport rep = run_batch(b, sink, worlds, control);
    if (rep.cancelled) throw EnvironmentError(out, "interrupted; run the same command to resume");
    if (!sharded) table["rows"].push_back(row_of(c, read_results(out).trials));
  }
  if (sharded) table["shard"] = std::to_string(spec.shard.index) + "/" + std::to_string(spec.shard.count);
  return table;
}

namespace {

//! Text of a Markdown table cell: '|' cannot split the cell, markup is shown as text, a newline cannot end the row.
std::string md_cell(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '|': o += "\\|"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '\n': case '\r': o += ' '; break;
      default: o += c;
    }
  }
  return o;
}

}  // namespace

std::string compare_markdown(const json& t) {
  auto pct = [](const json& r) {
    std::ostringstream os;
    os << std::fixed << std::setprecision(0) << 100.0 * r["rate"].get<double>() << "% [" << 100.0 * r["wilson95"][0].get<double>()
       << ", " << 100.0 * r["wilson95"][1].get<double>() << "]";
    return os.str();
  };
  auto num = [](const json& v) {
    if (!v.is_number()) return std::string("-");
    std::ostringstream os;
    os << std::fixed << std::setprecision(1) << v.get<double>();
    return os.str();
  };
  std::ostringstream os;
  os << "| scenario | strategy | herd model | trials | success (centre) | success (all) | time to goal [s] | herder distance [m] | largest spread [m] | min clearance [m] |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const json& r : t["rows"])
    os << "| " << md_cell(r["scenario"].get<std::string>()) << " | " << md_cell(r["strategy"].get<std::string>())
       << " | " << md_cell(r["herd_model"].get<std::string>()) << " | " << r["trials"] << " | " << pct(r["success_center"]) << " | "
       << pct(r["success_all"]) << " | " << num(r["time_to_goal_median"]) << " | " << num(r["herder_distance_mean"])
       << " | " << num(r["max_spread_median"]) << " | " << num(r["min_clearance_herd"]) << " |\n";
  return os.str();
}

}  // namespace herd::mission
