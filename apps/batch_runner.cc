#include "apps/batch_runner.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "apps/common.h"
#include "control/random.h"

namespace herd::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kBatchSchema = "herd.batch/1";

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

std::mutex& map_runner_mutex() {
  static std::mutex m;
  return m;
}
MapTrialRunner& map_runner() {
  static MapTrialRunner r;
  return r;
}
MapTrialRunner current_map_runner() {
  std::lock_guard<std::mutex> lock(map_runner_mutex());
  return map_runner();
}

// Writes all of `s` with as few write() calls as the kernel allows (one for any line of ordinary size).
void write_all(int fd, const std::string& s, const std::string& path) {
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t w = ::write(fd, s.data() + done, s.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(path + ": write failed: " + std::strerror(errno));
    }
    done += static_cast<std::size_t>(w);
  }
}

// Closes a file descriptor (and so releases its flock) on every path out of run_batch.
struct FdGuard {
  int fd{-1};
  ~FdGuard() {
    if (fd >= 0) ::close(fd);
  }
};

std::string shard_text(const Shard& s) { return std::to_string(s.index) + "/" + std::to_string(s.count); }

json header_json(const json& scenario, const std::string& file, const std::vector<std::string>& sweep_keys) {
  return {{"schema", kBatchSchema},
          {"fingerprint", scenario_fingerprint(scenario)},
          {"scenario_file", file},
          {"scenario", scenario},
          {"sweep_keys", sweep_keys}};
}

std::vector<std::string> header_sweep_keys(const json& h) {
  std::vector<std::string> keys;
  if (h.contains("sweep_keys") && h["sweep_keys"].is_array())
    for (const auto& k : h["sweep_keys"])
      if (k.is_string()) keys.push_back(k.get<std::string>());
  return keys;
}

std::string join(const std::vector<std::string>& v, const std::string& sep = ", ") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s.empty() ? "(none)" : s;
}

// Every header must describe the same scenario and the same swept keys.
void check_headers(const std::vector<json>& headers, const std::string& path, const std::string& fingerprint,
                   const std::vector<std::string>& sweep_keys, const std::string& what) {
  for (const auto& h : headers) {
    const std::string fp = h.value("fingerprint", "");
    if (fp != fingerprint)
      throw InputError(path + ": holds results of a different scenario (fingerprint " + fp + ", " + what + " " +
                       fingerprint + "); use another results file");
    const auto keys = header_sweep_keys(h);
    if (keys != sweep_keys)
      throw InputError(path + ": was written with sweep keys {" + join(keys) + "}, " + what + " sweeps {" +
                       join(sweep_keys) + "}; use another results file");
  }
}

json line_metrics(const control::Outcome& o) {
  json l;
  l["status"] = control::to_string(o.status);
  if (!o.reason.empty()) l["reason"] = o.reason;
  l["time_to_goal"] = o.time_to_goal ? json(round6(*o.time_to_goal)) : json(nullptr);
  l["final_goal_distance"] = round6(o.final_goal_distance);
  l["final_offset_distance"] = round6(o.final_offset_distance);
  l["min_offset_distance"] = round6(std::isfinite(o.min_offset_distance) ? o.min_offset_distance : o.final_offset_distance);
  l["max_spread"] = round6(o.max_spread);
  l["min_herder_separation"] = round6(o.min_herder_separation);
  double total = 0.0;
  for (double d : o.herder_distance) total += d;
  l["mean_herder_distance"] = round6(o.herder_distance.empty() ? 0.0 : total / o.herder_distance.size());
  l["simulated_time"] = round6(o.time);
  l["steps"] = o.steps;
  return l;
}

}  // namespace

void set_map_trial_runner(MapTrialRunner runner) {
  std::lock_guard<std::mutex> lock(map_runner_mutex());
  map_runner() = std::move(runner);
}

SweepAxis parse_sweep(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos)
    throw InputError("--sweep '" + spec + "': expected KEY=V1,V2,... (e.g. herd.noise.motion=0,0.5,1)");
  SweepAxis axis;
  axis.key = trim(spec.substr(0, eq));
  if (axis.key.empty()) throw InputError("--sweep '" + spec + "': empty key before '='");
  for (char c : axis.key)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.'))
      throw InputError("--sweep '" + spec + "': key '" + axis.key +
                       "' must be a dotted path of names (letters, digits, '_'), such as herd.noise.motion");
  if (axis.key.front() == '.' || axis.key.back() == '.' || axis.key.find("..") != std::string::npos)
    throw InputError("--sweep '" + spec + "': key '" + axis.key + "' has an empty path component");
  if (axis.key == "simulation.seed")
    throw InputError("--sweep '" + spec + "': simulation.seed cannot be swept: each trial's seed is derived from "
                     "the scenario's simulation.seed and the trial index (use --trials)");
  const std::string rest = spec.substr(eq + 1);
  std::vector<std::string> tokens;
  std::string cur;
  int depth = 0;
  bool quoted = false;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    const char c = rest[i];
    if (quoted) {
      cur += c;
      if (c == '\\' && i + 1 < rest.size()) cur += rest[++i];
      else if (c == '"') quoted = false;
      continue;
    }
    if (c == '"') quoted = true;
    if (c == '[' || c == '{') ++depth;
    if (c == ']' || c == '}') --depth;
    if (c == ',' && depth == 0) {
      tokens.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  tokens.push_back(cur);
  for (const auto& raw : tokens) {
    const std::string t = trim(raw);
    if (t.empty()) throw InputError("--sweep '" + spec + "': empty value in the list for key '" + axis.key + "'");
    json v = json::parse(t, nullptr, false);
    if (v.is_discarded()) v = t;  // a bare word such as uniform01
    for (const auto& prev : axis.values)
      if (prev == v) throw InputError("--sweep '" + spec + "': value " + t + " is listed twice for key '" + axis.key + "'");
    axis.values.push_back(v);
  }
  return axis;
}

Shard parse_shard(const std::string& spec) {
  const auto slash = spec.find('/');
  auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 9 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  const std::string a = slash == std::string::npos ? "" : spec.substr(0, slash);
  const std::string b = slash == std::string::npos ? "" : spec.substr(slash + 1);
  if (!digits(a) || !digits(b))
    throw InputError("--shard '" + spec + "': expected I/N with integers 0 <= I < N (e.g. 0/4 ... 3/4)");
  Shard s;
  s.index = std::stoi(a);
  s.count = std::stoi(b);
  if (s.count < 1) throw InputError("--shard '" + spec + "': the shard count N must be >= 1");
  if (s.index >= s.count)
    throw InputError("--shard '" + spec + "': the shard index I must be in [0, N) = [0, " + std::to_string(s.count) +
                     ") (shards are numbered from 0)");
  return s;
}

std::uint64_t trial_seed(std::uint64_t scenario_seed, std::uint64_t trial) {
  return control::Rng::substream(scenario_seed, trial).next() & ((std::uint64_t{1} << 53) - 1);
}

std::string scenario_fingerprint(const json& scenario) {
  const std::string s = scenario.dump();  // objects are key-sorted: a canonical form
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  std::ostringstream os;
  os << "fnv1a64:" << std::hex << std::setw(16) << std::setfill('0') << h;
  return os.str();
}

std::string trial_key(const json& line) {
  const json params = line.contains("parameters") ? line["parameters"] : json::object();
  return params.dump() + "#" + std::to_string(line.value("trial", -1LL));
}

namespace {

// The trial's scenario JSON: seed of the trial, trajectory switch, then the sweep values.
json trial_scenario_json(const json& scenario, const json& parameters, std::uint64_t seed, bool trajectory) {
  json j = scenario;
  set_dotted(&j, "simulation.seed", seed);
  set_dotted(&j, "simulation.record_trajectory", trajectory);
  for (auto it = parameters.begin(); it != parameters.end(); ++it) set_dotted(&j, it.key(), it.value());
  return j;
}

std::uint64_t base_seed(const Scenario& sc) { return sc.model.sim.seed; }

// parse_scenario with the sweep named in the message.
Scenario parse_trial(const json& j, const std::string& file, const json& parameters) {
  try {
    return parse_scenario(j, file);
  } catch (const InputError& e) {
    if (parameters.empty()) throw;
    throw InputError(std::string(e.what()) + " (with --sweep values " + parameters.dump() + ")");
  }
}

}  // namespace

namespace {

json run_seeded_trial(const json& scenario, const std::string& file, const json& parameters, int trial,
                      std::uint64_t seed, bool trajectory, bool timing) {
  const Scenario sc = parse_trial(trial_scenario_json(scenario, parameters, seed, trajectory), file, parameters);
  const auto t0 = std::chrono::steady_clock::now();
  control::Outcome out;
  std::optional<CollisionSummary> collisions;
  if (sc.map) {
    const MapTrialRunner runner = current_map_runner();
    if (!runner)
      throw InputError(file + ": key 'map': batches of map scenarios need the closed loop of `herd run`, which is "
                              "not built into this herd (apps/batch_runner.h: set_map_trial_runner)");
    MapTrialResult r = runner(sc);
    out = std::move(r.outcome);
    collisions = r.collisions;
  } else {
    const control::Controller controller(sc.model);
    const control::State st =
        control::initial_state(sc.model, controller, sc.mission, sc.sheep, sc.herders, sc.initial_orientation);
    out = control::simulate(sc.model, controller, sc.mission, st);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json line = line_metrics(out);
  line["trial"] = trial;
  line["seed"] = seed;
  line["parameters"] = parameters;
  if (collisions) {
    line["collisions"] = {{"herd", collisions->herd_collisions}, {"herders", collisions->herder_collisions}};
    line["min_clearance"] = {
        {"herd", collisions->herd_clearance ? json(round6(*collisions->herd_clearance)) : json(nullptr)},
        {"herders", collisions->herder_clearance ? json(round6(*collisions->herder_clearance)) : json(nullptr)}};
  }
  if (trajectory) {
    json t = json::array(), od = json::array();
    for (std::size_t k = 0; k < out.trajectory.t.size(); ++k) {
      t.push_back(round6(out.trajectory.t[k]));
      od.push_back(round6(out.trajectory.offset_distance[k]));
    }
    line["trajectory"] = {{"sample_interval", sc.model.sim.sample_interval}, {"t", t}, {"offset_distance", od}};
  }
  if (timing) line["wall_time"] = wall;
  return line;
}

}  // namespace

json run_trial(const json& scenario, const std::string& file, const json& parameters, int trial, bool trajectory,
               bool timing) {
  const Scenario base = parse_scenario(scenario, file);
  const std::uint64_t seed = trial_seed(base_seed(base), static_cast<std::uint64_t>(trial));
  return run_seeded_trial(scenario, file, parameters, trial, seed, trajectory, timing);
}

ResultsFile read_results(const std::string& path) {
  const std::string text = read_text_file(path, "a results file (.jsonl)");
  ResultsFile rf;
  std::size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    ++line_no;
    const auto nl = text.find('\n', pos);
    const bool complete = nl != std::string::npos;
    const std::string line = text.substr(pos, complete ? nl - pos : std::string::npos);
    const std::size_t end = complete ? nl + 1 : text.size();
    if (trim(line).empty()) {
      pos = end;
      if (complete) rf.valid_bytes = end;
      continue;
    }
    json j = json::parse(line, nullptr, false);
    const bool ok = !j.is_discarded() && j.is_object() &&
                    ((j.contains("schema") && j["schema"] == kBatchSchema) ||
                     (j.contains("trial") && j["trial"].is_number_integer()));
    if (!ok) {
      if (!complete) {  // a line cut short by a killed run
        rf.partial_last_line = true;
        break;
      }
      throw InputError(path + ":" + std::to_string(line_no) + ": not a herd batch results line (" +
                       (j.is_discarded() ? std::string("malformed JSON") : std::string("no 'trial' or 'schema'")) + ")");
    }
    if (j.contains("schema")) rf.headers.push_back(std::move(j));
    else rf.trials.push_back(std::move(j));
    if (!complete) rf.missing_final_newline = true;
    rf.valid_bytes = end;
    pos = end;
  }
  return rf;
}

BatchReport run_batch(const BatchOptions& opt) {
  BatchReport report;
  // Usage checks first: nothing is written when any of them fails.
  if (opt.trials < 1) throw InputError("--trials: must be >= 1, got " + std::to_string(opt.trials));
  if (opt.jobs < 0) throw InputError("--jobs: must be >= 0 (0 = one per hardware thread), got " + std::to_string(opt.jobs));
  if (opt.shard.count < 1 || opt.shard.index < 0 || opt.shard.index >= opt.shard.count)
    throw InputError("--shard " + shard_text(opt.shard) + ": expected 0 <= I < N");
  if (opt.output.empty() || opt.output == "-")
    throw InputError("-o: a results file is required (batches append to it and resume from it; stdout cannot)");
  {
    const fs::path out(opt.output);
    std::error_code ec;
    if (fs::is_directory(out, ec)) throw InputError(opt.output + ": output path is a directory");
    const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
    if (!fs::is_directory(dir, ec)) throw InputError(opt.output + ": output folder " + dir.string() + " does not exist");
  }
  const json scenario = read_json_file(opt.scenario_file);
  const Scenario base = parse_scenario(scenario, opt.scenario_file);
  if (base.map && !current_map_runner())
    throw InputError(opt.scenario_file + ": key 'map': batches of map scenarios need the closed loop of `herd run`, "
                     "which is not built into this herd (apps/batch_runner.h: set_map_trial_runner)");

  std::vector<std::string> sweep_keys;
  for (const auto& ax : opt.sweeps) {
    if (ax.values.empty()) throw InputError("--sweep " + ax.key + ": no values");
    for (const auto& k : sweep_keys) {
      if (k == ax.key) throw InputError("--sweep " + ax.key + ": the key is swept twice (give all values in one --sweep)");
      if (ax.key.rfind(k + ".", 0) == 0 || k.rfind(ax.key + ".", 0) == 0)
        throw InputError("--sweep " + ax.key + ": overlaps --sweep " + k + " (one is inside the other)");
    }
    sweep_keys.push_back(ax.key);
  }
  std::sort(sweep_keys.begin(), sweep_keys.end());

  // Sweep combinations (first axis slowest); each is checked now, with the seed of trial 0.
  std::vector<json> combos(1, json::object());
  for (const auto& ax : opt.sweeps) {
    std::vector<json> next;
    for (const auto& c : combos)
      for (const auto& v : ax.values) {
        json p = c;
        p[ax.key] = v;
        next.push_back(std::move(p));
      }
    combos = std::move(next);
  }
  std::set<std::string> seen_warnings;
  for (const auto& params : combos) {
    json j;
    try {
      j = trial_scenario_json(scenario, params, trial_seed(base_seed(base), 0), opt.trajectory);
    } catch (const InputError& e) {
      throw InputError(std::string(e.what()) + " (in " + opt.scenario_file + ")");
    }
    const Scenario sc = parse_trial(j, opt.scenario_file, params);
    for (const auto& w : sc.warnings)
      if (seen_warnings.insert(w).second) report.warnings.push_back(w);
  }
  report.tasks = combos.size() * static_cast<std::size_t>(opt.trials);

  // The results file: check what it holds (refusing another scenario's results), repair a cut last line.
  const std::string fingerprint = scenario_fingerprint(scenario);
  auto inspect = [&](ResultsFile* rf) {
    std::error_code ec;
    if (!fs::exists(opt.output, ec)) return;
    *rf = read_results(opt.output);
    check_headers(rf->headers, opt.output, fingerprint, sweep_keys, "this batch");
    if (rf->headers.empty() && !rf->trials.empty())
      throw InputError(opt.output + ": has trial lines but no herd.batch/1 header; use another results file");
  };
  ResultsFile existing;
  inspect(&existing);
  FdGuard fd;
  fd.fd = ::open(opt.output.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd.fd < 0) throw InputError(opt.output + ": cannot open for appending: " + std::strerror(errno));
  if (::flock(fd.fd, LOCK_EX | LOCK_NB) != 0)
    throw InputError(opt.output + ": another herd batch is writing this file (give each shard its own file)");
  existing = ResultsFile{};
  inspect(&existing);  // again, now that we hold the lock
  {
    struct stat st {};
    if (::fstat(fd.fd, &st) == 0 && static_cast<std::size_t>(st.st_size) > existing.valid_bytes) {
      report.repaired = static_cast<std::size_t>(st.st_size) - existing.valid_bytes;
      if (::ftruncate(fd.fd, static_cast<off_t>(existing.valid_bytes)) != 0)
        throw InputError(opt.output + ": cannot discard the partial last line: " + std::strerror(errno));
    }
  }
  if (existing.missing_final_newline) write_all(fd.fd, "\n", opt.output);
  if (existing.headers.empty())
    write_all(fd.fd, header_json(scenario, opt.scenario_file, sweep_keys).dump() + "\n", opt.output);

  std::set<std::string> done;
  for (const auto& t : existing.trials) done.insert(trial_key(t));
  struct Task {
    std::size_t combo;
    int trial;
  };
  std::vector<Task> pending;
  for (std::size_t c = 0; c < combos.size(); ++c)
    for (int i = 0; i < opt.trials; ++i) {
      const std::size_t t = c * static_cast<std::size_t>(opt.trials) + static_cast<std::size_t>(i);
      if (t % static_cast<std::size_t>(opt.shard.count) != static_cast<std::size_t>(opt.shard.index)) continue;
      ++report.in_shard;
      json probe = {{"parameters", combos[c]}, {"trial", i}};
      if (done.count(trial_key(probe))) {
        ++report.skipped;
        continue;
      }
      pending.push_back({c, i});
    }

  unsigned hw = std::thread::hardware_concurrency();
  std::size_t jobs = opt.jobs > 0 ? static_cast<std::size_t>(opt.jobs) : std::max(1u, hw);
  jobs = std::max<std::size_t>(1, std::min(jobs, pending.size()));
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex write_mutex;
  std::size_t finished = 0;
  std::exception_ptr failure;
  Progress progress("batch", static_cast<double>(pending.size()));
  const bool show = opt.progress;
  auto worker = [&] {
    for (;;) {
      if (stop.load()) return;
      const std::size_t k = next.fetch_add(1);
      if (k >= pending.size()) return;
      try {
        const Task& task = pending[k];
        const json line = run_seeded_trial(scenario, opt.scenario_file, combos[task.combo], task.trial,
                                           trial_seed(base_seed(base), static_cast<std::uint64_t>(task.trial)),
                                           opt.trajectory, opt.timing);
        const std::string text = line.dump() + "\n";
        std::lock_guard<std::mutex> lock(write_mutex);
        write_all(fd.fd, text, opt.output);
        ++finished;
        if (show) progress.update(static_cast<double>(finished));
      } catch (...) {
        std::lock_guard<std::mutex> lock(write_mutex);
        if (!failure) failure = std::current_exception();
        stop.store(true);
        return;
      }
    }
  };
  std::vector<std::thread> threads;
  for (std::size_t w = 1; w < jobs; ++w) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  progress.finish();
  ::fsync(fd.fd);
  report.ran = finished;
  if (failure) std::rethrow_exception(failure);
  return report;
}

std::size_t merge_results(const std::vector<std::string>& inputs, const std::string& output) {
  if (inputs.empty()) throw InputError("--merge: give the results files to merge");
  std::optional<json> header;
  std::map<std::string, json> lines;  // sorted by key
  std::size_t conflicts = 0;
  for (const auto& path : inputs) {
    const ResultsFile rf = read_results(path);
    if (rf.partial_last_line) std::cerr << "herd: warning: " << path << ": discarding a partial last line\n";
    if (rf.headers.empty() && !rf.trials.empty()) throw InputError(path + ": has trial lines but no herd.batch/1 header");
    for (const auto& h : rf.headers) {
      if (!header) {
        header = h;
        continue;
      }
      check_headers({h}, path, header->value("fingerprint", ""), header_sweep_keys(*header), "the first file has");
    }
    for (const auto& t : rf.trials) {
      const auto [it, inserted] = lines.emplace(trial_key(t), t);
      if (!inserted && it->second != t) ++conflicts;
    }
  }
  if (conflicts)
    std::cerr << "herd: warning: " << conflicts << " trial(s) appear with different contents (kept the first; "
              << "different herd versions or --timing?)\n";
  if (!header) throw InputError(inputs.front() + ": no herd.batch/1 results in the given files");
  // Stable order: parameters (as JSON values), then trial index.
  std::vector<const json*> order;
  for (const auto& kv : lines) order.push_back(&kv.second);
  std::sort(order.begin(), order.end(), [](const json* a, const json* b) {
    const json pa = a->value("parameters", json::object()), pb = b->value("parameters", json::object());
    if (pa != pb) return pa < pb;
    return a->value("trial", 0LL) < b->value("trial", 0LL);
  });
  std::string text = header->dump() + "\n";
  for (const json* l : order) text += l->dump() + "\n";
  write_atomic(output, text);
  return order.size();
}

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
  throw InputError("--success '" + spec + "': expected held, reached or within:D with a distance D > 0 [m]");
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

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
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
      throw InputError("--by " + k + ": not a swept key of these results (swept: " +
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

}  // namespace herd::app
