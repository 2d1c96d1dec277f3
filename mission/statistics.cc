#include "herd/mission/statistics.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include "herd/core/error.h"
#include "herd/mission/records.h"
#include "herd/mission/result.h"

namespace herd::mission {
using nlohmann::json;

namespace {
std::string join(const std::vector<std::string>& v, const std::string& sep = ", ") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s.empty() ? "(none)" : s;
}
}  // namespace

Interval wilson_interval(std::size_t k, std::size_t n, double z) {
  if (n == 0) return {0.0, 1.0};
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn, z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denom;
  const double half = z / denom * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::nan("");
  const double h = (static_cast<double>(sorted.size()) - 1.0) * std::clamp(q, 0.0, 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

SuccessRule parse_success_rule(const std::string& spec) {
  SuccessRule r;
  if (spec == "held") return r;
  if (spec == "reached") {
    r.kind = SuccessRule::Kind::kReached;
    return r;
  }
  if (spec.rfind("within:", 0) == 0) {
    const std::string num = spec.substr(7);
    char* end = nullptr;
    const double d = std::strtod(num.c_str(), &end);
    if (!num.empty() && end && *end == '\0' && std::isfinite(d) && d > 0.0) {
      r.kind = SuccessRule::Kind::kWithin;
      r.distance = d;
      return r;
    }
  }
  throw InputError("", "--success", "expected held, reached or within:D with a distance D > 0 [m], got '" + spec + "'");
}

namespace {

bool is_success(const TrialRecord& t, const SuccessRule& rule) {
  switch (rule.kind) {
    case SuccessRule::Kind::kHeld: return t.status == "reached_goal";
    case SuccessRule::Kind::kReached: return t.time_to_goal.has_value();
    case SuccessRule::Kind::kWithin: return t.final_offset_distance && *t.final_offset_distance <= rule.distance;
  }
  return false;
}

std::string rule_text(const SuccessRule& r) {
  switch (r.kind) {
    case SuccessRule::Kind::kHeld: return "held";
    case SuccessRule::Kind::kReached: return "reached";
    case SuccessRule::Kind::kWithin: {
      std::ostringstream os;
      os << "within:" << r.distance;
      return os.str();
    }
  }
  return "";
}

MetricStats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  MetricStats s;
  s.n = v.size();
  if (v.empty()) return s;
  s.min = round6(v.front());
  s.q10 = round6(quantile(v, 0.10));
  s.q25 = round6(quantile(v, 0.25));
  s.median = round6(quantile(v, 0.50));
  s.q75 = round6(quantile(v, 0.75));
  s.q90 = round6(quantile(v, 0.90));
  s.max = round6(v.back());
  return s;
}

std::string value_text(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

std::string num(const std::optional<double>& v, int precision) {
  if (!v) return "-";
  std::ostringstream os;
  os << std::fixed << std::setprecision(precision) << *v;
  return os.str();
}

// The text of a group's value of `key` ("null" when the group has none).
std::string param_text(const Summary& g, const std::string& key) {
  return value_text(g.parameters.contains(key) ? g.parameters[key] : json(nullptr));
}

// A quantile range "q25-q75", "-" when the metric has no values.
std::string range(const MetricStats& m, int precision) {
  return m.q25 ? num(m.q25, precision) + "-" + num(m.q75, precision) : "-";
}

// The CSV cells of one metric: n, then min, q10, q25, median, q75, q90, max ("" when absent).
std::vector<std::string> metric_cells(const MetricStats& m) {
  std::vector<std::string> r{std::to_string(m.n)};
  for (const auto* q : {&m.min, &m.q10, &m.q25, &m.median, &m.q75, &m.q90, &m.max}) r.push_back(*q ? json(**q).dump() : "");
  return r;
}

// The groups of a summary, typed.
std::vector<Summary> groups_of(const json& s) {
  std::vector<Summary> out;
  for (std::size_t i = 0; i < s["groups"].size(); ++i)
    out.push_back(summary_from_json(s["groups"][i], "summary groups[" + std::to_string(i) + "]"));
  return out;
}

//! True when all of s is one number (strtod): "-1.5" is data, "-1+1" or "=A1" is not.
bool is_number_text(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  (void)std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

//! A CSV field: quoted when it holds a comma, quote or line break; a text starting with = + - @, a tab or a
//! carriage return (a formula to a spreadsheet) is prefixed with ' so that it stays text. Numbers are kept.
std::string csv_field(std::string s) {
  if (!s.empty() && std::string("=+-@\t\r").find(s[0]) != std::string::npos && !is_number_text(s)) s = "'" + s;
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

namespace {

struct Acc {
  std::size_t n{0}, success{0}, held{0}, reached{0};
  std::map<std::string, std::uint64_t> status;
  std::vector<double> ttg, fod, fgd, mod;
};

void add(const TrialRecord& t, const SuccessRule& rule, Acc* a) {
  ++a->n;
  a->success += is_success(t, rule) ? 1 : 0;
  a->held += is_success(t, SuccessRule{SuccessRule::Kind::kHeld, 0.0}) ? 1 : 0;
  a->reached += is_success(t, SuccessRule{SuccessRule::Kind::kReached, 0.0}) ? 1 : 0;
  ++a->status[t.status];
  const auto push = [](const std::optional<double>& v, std::vector<double>* to) {
    if (v) to->push_back(*v);
  };
  push(t.time_to_goal, &a->ttg);
  push(t.final_offset_distance, &a->fod);
  push(t.final_goal_distance, &a->fgd);
  push(t.min_offset_distance, &a->mod);
}

Summary group_summary(const std::vector<std::string>& by, const json& key, const Acc& a) {
  Summary g;
  for (std::size_t i = 0; i < by.size(); ++i) g.parameters[by[i]] = key[i];
  g.n = a.n;
  g.successes = a.success;
  g.success_rate = a.n ? static_cast<double>(a.success) / a.n : 0.0;
  const Interval ci = wilson_interval(a.success, a.n);
  g.wilson95 = {ci.lo, ci.hi};
  g.held = a.held;
  g.reached = a.reached;
  g.status = a.status;
  g.time_to_goal = stats(a.ttg);
  g.final_offset_distance = stats(a.fod);
  g.final_goal_distance = stats(a.fgd);
  g.min_offset_distance = stats(a.mod);
  return g;
}

std::vector<TrialRecord> records_of(const std::vector<json>& trials) {
  std::vector<TrialRecord> out;
  for (std::size_t i = 0; i < trials.size(); ++i)
    out.push_back(trial_record_from_json(trials[i], "trial line " + std::to_string(i + 1)));
  return out;
}

}  // namespace

json summarize(const std::vector<json>& lines, const SummaryOptions& opt) {
  const std::vector<TrialRecord> trials = records_of(lines);
  std::set<std::string> swept;
  for (const auto& t : trials)
    for (auto it = t.parameters.begin(); it != t.parameters.end(); ++it) swept.insert(it.key());
  std::vector<std::string> by = opt.by;
  if (by.empty()) by.assign(swept.begin(), swept.end());
  for (const auto& k : by)
    if (!swept.count(k))
      throw InputError("", "--by", k + " is not a swept key of these results (swept: " +
                       join(std::vector<std::string>(swept.begin(), swept.end())) + ")");
  std::map<json, Acc> groups;
  for (const auto& t : trials) {
    json key = json::array();
    for (const auto& k : by) key.push_back(t.parameters.contains(k) ? t.parameters[k] : json(nullptr));
    add(t, opt.success, &groups[key]);
  }
  json out = {{"schema", "herd.summary/1"}, {"by", by}, {"success_rule", rule_text(opt.success)},
              {"trials", trials.size()}, {"groups", json::array()}};
  for (const auto& [key, a] : groups) out["groups"].push_back(to_json(group_summary(by, key, a)));
  return out;
}

std::string summary_table(const json& s) {
  std::vector<std::string> head;
  for (const auto& k : s["by"]) head.push_back(k.get<std::string>());
  const std::vector<std::string> cols{"n", "success", "rate", "wilson95", "ttg_median", "ttg_q25-q75",
                                      "final_p_median", "final_p_q25-q75"};
  head.insert(head.end(), cols.begin(), cols.end());
  std::vector<std::vector<std::string>> rows{head};
  for (const Summary& g : groups_of(s)) {
    std::vector<std::string> r;
    for (const auto& k : s["by"]) r.push_back(param_text(g, k.get<std::string>()));
    r.push_back(std::to_string(g.n));
    r.push_back(std::to_string(g.successes));
    std::ostringstream rate, ci;
    rate << std::fixed << std::setprecision(1) << 100.0 * g.success_rate << "%";
    ci << std::fixed << std::setprecision(1) << "[" << 100.0 * g.wilson95.at(0) << ", " << 100.0 * g.wilson95.at(1) << "]%";
    r.push_back(rate.str());
    r.push_back(ci.str());
    r.push_back(num(g.time_to_goal.median, 2));
    r.push_back(range(g.time_to_goal, 2));
    r.push_back(num(g.final_offset_distance.median, 3));
    r.push_back(range(g.final_offset_distance, 3));
    rows.push_back(std::move(r));
  }
  std::vector<std::size_t> width(head.size(), 0);
  for (const auto& r : rows)
    for (std::size_t c = 0; c < r.size(); ++c) width[c] = std::max(width[c], r[c].size());
  std::ostringstream os;
  os << "# success = " << s["success_rule"].get<std::string>() << ", " << s["trials"].get<std::size_t>()
     << " trials; time_to_goal over the trials that reached the goal; final_p = final offset-point distance [m]\n";
  for (const auto& r : rows) {
    for (std::size_t c = 0; c < r.size(); ++c)
      os << (c ? "  " : "") << std::setw(static_cast<int>(width[c])) << (c < s["by"].size() ? std::left : std::right)
         << r[c];
    os << "\n";
  }
  return os.str();
}

std::string summary_csv(const json& s) {
  std::ostringstream os;
  std::vector<std::string> head;
  for (const auto& k : s["by"]) head.push_back(k.get<std::string>());
  for (const char* c : {"n", "successes", "success_rate", "wilson95_lo", "wilson95_hi", "held", "reached"})
    head.push_back(c);
  for (const char* m : {"time_to_goal", "final_offset_distance", "final_goal_distance"})
    for (const char* q : {"n", "min", "q10", "q25", "median", "q75", "q90", "max"}) head.push_back(std::string(m) + "_" + q);
  for (std::size_t i = 0; i < head.size(); ++i) os << (i ? "," : "") << csv_field(head[i]);
  os << "\n";
  for (const Summary& g : groups_of(s)) {
    std::vector<std::string> r;
    for (const auto& k : s["by"]) r.push_back(param_text(g, k.get<std::string>()));
    r.push_back(std::to_string(g.n));
    r.push_back(std::to_string(g.successes));
    r.push_back(json(g.success_rate).dump());
    r.push_back(json(g.wilson95.at(0)).dump());
    r.push_back(json(g.wilson95.at(1)).dump());
    r.push_back(std::to_string(g.held));
    r.push_back(std::to_string(g.reached));
    for (const MetricStats* m : {&g.time_to_goal, &g.final_offset_distance, &g.final_goal_distance})
      for (std::string& c : metric_cells(*m)) r.push_back(std::move(c));
    for (std::size_t i = 0; i < r.size(); ++i) os << (i ? "," : "") << csv_field(r[i]);
    os << "\n";
  }
  return os.str();
}

}  // namespace herd::mission
