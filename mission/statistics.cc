#include "herd/mission/statistics.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include "herd/core/error.h"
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

bool is_success(const json& t, const SuccessRule& rule) {
  switch (rule.kind) {
    case SuccessRule::Kind::kHeld: return t.value("status", "") == "reached_goal";
    case SuccessRule::Kind::kReached: return t.contains("time_to_goal") && t["time_to_goal"].is_number();
    case SuccessRule::Kind::kWithin:
      return t.contains("final_offset_distance") && t["final_offset_distance"].is_number() &&
             t["final_offset_distance"].get<double>() <= rule.distance;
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

json stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  json s = {{"n", v.size()}};
  if (v.empty()) return s;
  s["min"] = round6(v.front());
  s["q10"] = round6(quantile(v, 0.10));
  s["q25"] = round6(quantile(v, 0.25));
  s["median"] = round6(quantile(v, 0.50));
  s["q75"] = round6(quantile(v, 0.75));
  s["q90"] = round6(quantile(v, 0.90));
  s["max"] = round6(v.back());
  return s;
}

std::string value_text(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

std::string num(const json& s, const char* key, int precision = 3) {
  if (!s.contains(key) || !s[key].is_number()) return "-";
  std::ostringstream os;
  os << std::fixed << std::setprecision(precision) << s[key].get<double>();
  return os.str();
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

json summarize(const std::vector<json>& trials, const SummaryOptions& opt) {
  std::set<std::string> swept;
  for (const auto& t : trials)
    if (t.contains("parameters") && t["parameters"].is_object())
      for (auto it = t["parameters"].begin(); it != t["parameters"].end(); ++it) swept.insert(it.key());
  std::vector<std::string> by = opt.by;
  if (by.empty()) by.assign(swept.begin(), swept.end());
  for (const auto& k : by)
    if (!swept.count(k))
      throw InputError("", "--by", k + " is not a swept key of these results (swept: " +
                       join(std::vector<std::string>(swept.begin(), swept.end())) + ")");
  struct Acc {
    std::size_t n{0}, success{0}, held{0}, reached{0};
    std::map<std::string, std::size_t> status;
    std::vector<double> ttg, fod, fgd, mod;
  };
  std::map<json, Acc> groups;
  for (const auto& t : trials) {
    json key = json::array();
    const json params = t.value("parameters", json::object());
    for (const auto& k : by) key.push_back(params.contains(k) ? params[k] : json(nullptr));
    Acc& a = groups[key];
    ++a.n;
    a.success += is_success(t, opt.success) ? 1 : 0;
    a.held += is_success(t, SuccessRule{SuccessRule::Kind::kHeld, 0.0}) ? 1 : 0;
    a.reached += is_success(t, SuccessRule{SuccessRule::Kind::kReached, 0.0}) ? 1 : 0;
    ++a.status[t.value("status", "unknown")];
    if (t.contains("time_to_goal") && t["time_to_goal"].is_number()) a.ttg.push_back(t["time_to_goal"].get<double>());
    auto add = [&t](const char* k, std::vector<double>* v) {
      if (t.contains(k) && t[k].is_number()) v->push_back(t[k].get<double>());
    };
    add("final_offset_distance", &a.fod);
    add("final_goal_distance", &a.fgd);
    add("min_offset_distance", &a.mod);
  }
  json out = {{"schema", "herd.summary/1"}, {"by", by}, {"success_rule", rule_text(opt.success)},
              {"trials", trials.size()}, {"groups", json::array()}};
  for (const auto& [key, a] : groups) {
    json g;
    json params = json::object();
    for (std::size_t i = 0; i < by.size(); ++i) params[by[i]] = key[i];
    g["parameters"] = params;
    g["n"] = a.n;
    g["successes"] = a.success;
    g["success_rate"] = a.n ? static_cast<double>(a.success) / a.n : 0.0;
    const Interval ci = wilson_interval(a.success, a.n);
    g["wilson95"] = {ci.lo, ci.hi};
    g["held"] = a.held;
    g["reached"] = a.reached;
    g["status"] = a.status;
    g["time_to_goal"] = stats(a.ttg);
    g["final_offset_distance"] = stats(a.fod);
    g["final_goal_distance"] = stats(a.fgd);
    g["min_offset_distance"] = stats(a.mod);
    out["groups"].push_back(std::move(g));
  }
  return out;
}

std::string summary_table(const json& s) {
  std::vector<std::string> head;
  for (const auto& k : s["by"]) head.push_back(k.get<std::string>());
  const std::vector<std::string> cols{"n", "success", "rate", "wilson95", "ttg_median", "ttg_q25-q75",
                                      "final_p_median", "final_p_q25-q75"};
  head.insert(head.end(), cols.begin(), cols.end());
  std::vector<std::vector<std::string>> rows{head};
  for (const auto& g : s["groups"]) {
    std::vector<std::string> r;
    for (const auto& k : s["by"]) r.push_back(value_text(g["parameters"][k.get<std::string>()]));
    r.push_back(std::to_string(g["n"].get<std::size_t>()));
    r.push_back(std::to_string(g["successes"].get<std::size_t>()));
    std::ostringstream rate, ci;
    rate << std::fixed << std::setprecision(1) << 100.0 * g["success_rate"].get<double>() << "%";
    ci << std::fixed << std::setprecision(1) << "[" << 100.0 * g["wilson95"][0].get<double>() << ", "
       << 100.0 * g["wilson95"][1].get<double>() << "]%";
    r.push_back(rate.str());
    r.push_back(ci.str());
    const json& ttg = g["time_to_goal"];
    const json& fod = g["final_offset_distance"];
    r.push_back(num(ttg, "median", 2));
    r.push_back(ttg.contains("q25") ? num(ttg, "q25", 2) + "-" + num(ttg, "q75", 2) : "-");
    r.push_back(num(fod, "median", 3));
    r.push_back(fod.contains("q25") ? num(fod, "q25", 3) + "-" + num(fod, "q75", 3) : "-");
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
  const std::vector<std::string> metrics{"time_to_goal", "final_offset_distance", "final_goal_distance"};
  const std::vector<std::string> qs{"n", "min", "q10", "q25", "median", "q75", "q90", "max"};
  for (const auto& m : metrics)
    for (const auto& q : qs) head.push_back(m + "_" + q);
  for (std::size_t i = 0; i < head.size(); ++i) os << (i ? "," : "") << csv_field(head[i]);
  os << "\n";
  for (const auto& g : s["groups"]) {
    std::vector<std::string> r;
    for (const auto& k : s["by"]) r.push_back(value_text(g["parameters"][k.get<std::string>()]));
    r.push_back(std::to_string(g["n"].get<std::size_t>()));
    r.push_back(std::to_string(g["successes"].get<std::size_t>()));
    r.push_back(json(g["success_rate"]).dump());
    r.push_back(json(g["wilson95"][0]).dump());
    r.push_back(json(g["wilson95"][1]).dump());
    r.push_back(std::to_string(g["held"].get<std::size_t>()));
    r.push_back(std::to_string(g["reached"].get<std::size_t>()));
    for (const auto& m : metrics)
      for (const auto& q : qs) r.push_back(g[m].contains(q) ? g[m][q].dump() : "");
    for (std::size_t i = 0; i < r.size(); ++i) os << (i ? "," : "") << csv_field(r[i]);
    os << "\n";
  }
  return os.str();
}

}  // namespace herd::mission
