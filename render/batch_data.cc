// Batch lines into trials and groups.
#include "render/batch_data.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "herd/core/error.h"
#include "herd/mission/io.h"
#include "herd/mission/records.h"
#include "herd/mission/results_file.h"
#include "render/svg_writer.h"

namespace herd::render::detail {
using nlohmann::json;

namespace {

//! Errors of one line: "FILE: line N: key 'KEY': RULE".
class LineSource {
 public:
  LineSource(const std::string& file, std::size_t line) : file_(file + ": line " + std::to_string(line)) {}
  [[noreturn]] void fail(const std::string& key, const std::string& rule) const { throw InputError(file_, key, rule); }
  const std::string& where() const { return file_; }

 private:
  std::string file_;
};

const json* child(const json& obj, const char* key) {
  if (!obj.is_object()) return nullptr;
  const auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

double as_number(const LineSource& src, const json& j, const std::string& path) {
  if (!j.is_number()) src.fail(path, std::string("expected a number, got ") + j.type_name());
  const double v = j.get<double>();
  if (!std::isfinite(v)) src.fail(path, "expected a finite number");
  return v;
}

std::optional<double> opt_number(const LineSource& src, const json& obj, const char* key, const std::string& path) {
  const json* c = child(obj, key);
  if (!c || c->is_null()) return std::nullopt;
  return as_number(src, *c, path);
}

std::vector<double> as_numbers(const LineSource& src, const json& j, const std::string& path, bool allow_null) {
  if (!j.is_array()) src.fail(path, std::string("expected an array of numbers, got ") + j.type_name());
  std::vector<double> out;
  out.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (allow_null && j[i].is_null()) {
      out.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    out.push_back(as_number(src, j[i], path + "[" + std::to_string(i) + "]"));
  }
  return out;
}

//! Orders JSON parameter values: numbers numerically, then everything else by text.
bool value_less(const json& a, const json& b) {
  if (a.is_number() && b.is_number()) return a.get<double>() < b.get<double>();
  if (a.is_number() != b.is_number()) return a.is_number();
  return value_text(a) < value_text(b);
}

//! A trial line; nullopt for a header line (herd.batch/1), which describes the batch. Beside the TrialRecord keys,
//! two layouts of other tools' lines are read when the typed keys are absent (docs/render.md "Batch pictures"):
//! metrics.time_to_goal and top-level t / offset_distance.
std::optional<Trial> read_trial(const json& j, const LineSource& src) {
  if (!j.is_object()) src.fail("trial", std::string("expected a JSON object per line, got ") + j.type_name());
  if (const json* sch = child(j, "schema"); sch && !child(j, "trial")) {
    if (!sch->is_string() || sch->get<std::string>().rfind("herd.batch/", 0) != 0)
      src.fail("schema", "expected a batch header \"herd.batch/1\" or a trial line, got " + sch->dump());
    return std::nullopt;
  }
  const mission::TrialRecord r = mission::trial_record_from_json(j, src.where());
  Trial tr;
  tr.success = r.status == "reached_goal";
  tr.params = r.parameters;
  tr.time_to_goal = r.time_to_goal;
  if (const json* m = child(j, "metrics"); !tr.time_to_goal && m && m->is_object())  // older lines
    tr.time_to_goal = opt_number(src, *m, "time_to_goal", "metrics.time_to_goal");
  if (r.trajectory) {
    tr.t = r.trajectory->t;
    tr.od = r.trajectory->offset_distance;
  } else if (const json* od = child(j, "offset_distance"); od && od->is_array()) {  // ||p||(t) at the top level
    const json* tt = child(j, "t");
    if (!tt) src.fail("t", "is required beside offset_distance");
    tr.t = as_numbers(src, *tt, "t", false);
    tr.od = as_numbers(src, *od, "offset_distance", true);
  }
  const std::string base = r.trajectory ? "trajectory." : "";
  if (tr.t.size() != tr.od.size())
    src.fail(base + "offset_distance", "expected " + std::to_string(tr.t.size()) + " entries (one per 't'), got " +
                                           std::to_string(tr.od.size()));
  return tr;
}

std::string group_label(const json& p, const std::vector<std::string>& keys) {
  std::string g;
  for (const auto& k : keys) {
    if (!g.empty()) g += ", ";
    g += k + "=" + (p.contains(k) ? value_text(p[k]) : std::string("-"));
  }
  return g.empty() ? std::string("all trials") : g;
}

//! Groups: one per distinct parameter combination; order and rank by value.
void group_trials(BatchData* b) {
  for (auto& tr : b->trials) {
    tr.group = group_label(tr.params, b->keys);
    auto it = b->group_index.find(tr.group);
    if (it == b->group_index.end()) {
      it = b->group_index.emplace(tr.group, b->groups.size()).first;
      b->groups.push_back(Group{tr.group, tr.params, 0, 0, {}});
    }
    Group& g = b->groups[it->second];
    ++g.n;
    if (tr.success) {
      ++g.ok;
      if (tr.time_to_goal) g.ttg.push_back(*tr.time_to_goal);
    }
  }
  b->order.resize(b->groups.size());
  for (std::size_t i = 0; i < b->order.size(); ++i) b->order[i] = i;
  std::stable_sort(b->order.begin(), b->order.end(), [&](std::size_t x, std::size_t y) {
    for (const auto& k : b->keys) {
      const json va = b->param(x, k), vb = b->param(y, k);
      if (value_less(va, vb)) return true;
      if (value_less(vb, va)) return false;
    }
    return false;
  });
  b->rank.resize(b->groups.size());
  for (std::size_t i = 0; i < b->order.size(); ++i) b->rank[b->order[i]] = i;
}

//! x axis: the first swept key (numeric when all its values are numbers); one series per setting of the others.
void make_series(BatchData* b) {
  b->xkey = b->keys.empty() ? std::string() : b->keys[0];
  for (auto g : b->order) {
    const json v = b->param(g, b->xkey);
    if (std::none_of(b->xvals.begin(), b->xvals.end(), [&](const json& x) { return x == v; })) b->xvals.push_back(v);
  }
  std::sort(b->xvals.begin(), b->xvals.end(), value_less);
  b->numeric = !b->xkey.empty() && b->xvals.size() > 1;
  for (const auto& v : b->xvals)
    if (!v.is_number()) b->numeric = false;
  b->series_of.assign(b->groups.size(), "");
  for (auto g : b->order) {
    std::string lab;
    for (std::size_t i = 1; i < b->keys.size(); ++i) {
      const json& params = b->groups[g].params;
      lab += (lab.empty() ? "" : ", ") + b->keys[i] + "=" +
             (params.contains(b->keys[i]) ? value_text(params[b->keys[i]]) : std::string("-"));
    }
    b->series_of[g] = lab;
    if (std::find(b->series_labels.begin(), b->series_labels.end(), lab) == b->series_labels.end())
      b->series_labels.push_back(lab);
  }
}

}  // namespace

std::string value_text(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number()) return num(v.get<double>(), 6);
  return v.dump();
}

std::size_t BatchData::series_index(std::size_t g) const {
  return static_cast<std::size_t>(std::find(series_labels.begin(), series_labels.end(), series_of[g]) -
                                  series_labels.begin());
}

json BatchData::param(std::size_t g, const std::string& key) const {
  return groups[g].params.contains(key) ? groups[g].params[key] : json();
}

BatchData read_batch(const std::vector<json>& lines, const std::string& source) {
  BatchData b;
  for (std::size_t li = 0; li < lines.size(); ++li) {
    std::optional<Trial> tr = read_trial(lines[li], LineSource(source, li + 1));
    if (!tr) continue;
    for (const auto& kv : tr->params.items())
      if (std::find(b.keys.begin(), b.keys.end(), kv.key()) == b.keys.end()) b.keys.push_back(kv.key());
    b.trials.push_back(std::move(*tr));
  }
  if (b.trials.empty()) throw InputError(source, "", "no trial lines (expected one JSON object per trial)");
  group_trials(&b);
  make_series(&b);
  b.any_curves = std::any_of(b.trials.begin(), b.trials.end(), [](const Trial& t) { return !t.t.empty(); });
  return b;
}

std::vector<json> parse_lines(const std::string& text, const std::string& path, std::size_t* partial,
                              std::vector<std::size_t>* line_numbers) {
  std::vector<json> lines;
  std::istringstream ls(text);
  std::string line;
  std::size_t no = 0;
  while (std::getline(ls, line)) {
    ++no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    try {
      if (mission::json_depth(line) > mission::kMaxJsonDepth)
        throw InputError(path + ":" + std::to_string(no), "", "JSON nested deeper than the limit of " +
                                                                  std::to_string(mission::kMaxJsonDepth) + " levels");
      lines.push_back(json::parse(line));
      if (lines.back().is_object() && (lines.back().contains("schema") || lines.back().contains("trial")))
        mission::check_results_line(lines.back(), path + ":" + std::to_string(no));
      if (line_numbers) line_numbers->push_back(no);
    } catch (const json::exception& e) {
      if (ls.eof() && !text.empty() && text.back() != '\n') {
        if (partial) *partial = no;
        break;
      }
      throw InputError(path + ": line " + std::to_string(no), "", std::string("malformed JSON (") + e.what() + ")");
    }
  }
  return lines;
}

}  // namespace herd::render::detail
