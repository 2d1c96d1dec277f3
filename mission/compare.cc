#include "herd/mission/compare.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "herd/core/error.h"
#include "herd/mission/io.h"
#include "herd/mission/records.h"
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

SuccessRate rate(std::size_t k, std::size_t n) {
  const Interval ci = wilson_interval(k, n);
  return {k, n ? static_cast<double>(k) / n : 0.0, {ci.lo, ci.hi}};
}

std::optional<double> number_or_null(double v) { return std::isfinite(v) ? std::optional<double>(round6(v)) : std::nullopt; }

// The table row of one cell from its trial lines (in trial order, so that sums do not depend on who ran what).
CompareCell row_of(const Cell& c, const std::vector<json>& lines, const std::string& file) {
  std::vector<TrialRecord> trials;
  for (std::size_t i = 0; i < lines.size(); ++i) trials.push_back(trial_record_from_json(lines[i], file));
  std::sort(trials.begin(), trials.end(), [](const TrialRecord& a, const TrialRecord& b) { return a.trial < b.trial; });
  std::size_t center = 0, all = 0;
  std::vector<double> ttg, dist, spread;
  double clearance = std::numeric_limits<double>::infinity();
  CompareCell row;
  row.scenario = c.scenario_name;
  row.strategy = c.strategy;
  row.herd_model = c.model;
  row.trials = trials.size();
  for (const TrialRecord& l : trials) {
    center += l.held && l.held->center;
    all += l.held && l.held->all;
    ++row.status[l.status];
    if (l.time_to_goal) ttg.push_back(*l.time_to_goal);
    if (l.mean_herder_distance) dist.push_back(*l.mean_herder_distance);
    if (l.max_spread) spread.push_back(*l.max_spread);
    if (l.min_clearance && l.min_clearance->herd) clearance = std::min(clearance, *l.min_clearance->herd);
  }
  double mean_dist = 0.0;
  for (double d : dist) mean_dist += d / static_cast<double>(dist.size());
  row.success_center = rate(center, trials.size());
  row.success_all = rate(all, trials.size());
  row.time_to_goal_median = number_or_null(median(ttg));
  if (!dist.empty()) row.herder_distance_mean = round6(mean_dist);
  row.max_spread_median = number_or_null(median(spread));
  row.min_clearance_herd = number_or_null(clearance);
  return row;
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
    if (!sharded) table["rows"].push_back(to_json(row_of(c, read_results(out).trials, out)));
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
  auto pct = [](const SuccessRate& r) {
    std::ostringstream os;
    os << std::fixed << std::setprecision(0) << 100.0 * r.rate << "% [" << 100.0 * r.wilson95.at(0) << ", "
       << 100.0 * r.wilson95.at(1) << "]";
    return os.str();
  };
  auto num = [](const std::optional<double>& v) {
    if (!v) return std::string("-");
    std::ostringstream os;
    os << std::fixed << std::setprecision(1) << *v;
    return os.str();
  };
  std::ostringstream os;
  os << "| scenario | strategy | herd model | trials | success (centre) | success (all) | time to goal [s] | herder distance [m] | largest spread [m] | min clearance [m] |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < t["rows"].size(); ++i) {
    const CompareCell r = compare_cell_from_json(t["rows"][i], "rows[" + std::to_string(i) + "]");
    os << "| " << md_cell(r.scenario) << " | " << md_cell(r.strategy) << " | " << md_cell(r.herd_model) << " | "
       << r.trials << " | " << pct(r.success_center) << " | " << pct(r.success_all) << " | "
       << num(r.time_to_goal_median) << " | " << num(r.herder_distance_mean) << " | " << num(r.max_spread_median)
       << " | " << num(r.min_clearance_herd) << " |\n";
  }
  return os.str();
}

}  // namespace herd::mission
