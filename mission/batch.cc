#include "herd/mission/batch.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <mutex>
#include <sstream>
#include <thread>

#include "herd/core/error.h"
#include "herd/control/random.h"
#include "herd/mission/io.h"

namespace herd::mission {
using nlohmann::json;

namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

std::uint64_t base_seed(const Scenario& sc) { return sc.model.sim.seed; }

// parse_scenario with the sweep named in the message.
Scenario parse_trial(const json& j, const std::string& file, const json& parameters) {
  try {
    return parse_scenario(j, file);
  } catch (const InputError& e) {
    if (parameters.empty()) throw;
    throw InputError(e.with_context(" (with --sweep values " + parameters.dump() + ")"));
  }
}


}  // namespace

SweepAxis parse_sweep(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos)
    throw InputError("", "--sweep", "'" + spec + "': expected KEY=V1,V2,... (e.g. herd.noise.motion=0,0.5,1)");
  SweepAxis axis;
  axis.key = trim(spec.substr(0, eq));
  if (axis.key.empty()) throw InputError("", "--sweep", "'" + spec + "': empty key before '='");
  for (char c : axis.key)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.'))
      throw InputError("", "--sweep", "'" + spec + "': key '" + axis.key +
                       "' must be a dotted path of names (letters, digits, '_'), such as herd.noise.motion");
  if (axis.key.front() == '.' || axis.key.back() == '.' || axis.key.find("..") != std::string::npos)
    throw InputError("", "--sweep", "'" + spec + "': key '" + axis.key + "' has an empty path component");
  if (axis.key == "simulation.seed")
    throw InputError("", "--sweep", "'" + spec + "': simulation.seed cannot be swept: each trial's seed is derived from "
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
    if (t.empty()) throw InputError("", "--sweep", "'" + spec + "': empty value in the list for key '" + axis.key + "'");
    if (json_depth(t) > kMaxJsonDepth)
      throw InputError("", "--sweep", "'" + spec.substr(0, 60) + "': a value for key '" + axis.key +
                       "' is JSON nested deeper than the limit of " + std::to_string(kMaxJsonDepth) + " levels");
    json v = json::parse(t, nullptr, false);
    if (v.is_discarded()) v = t;  // a bare word such as uniform01
    for (const auto& prev : axis.values)
      if (prev == v) throw InputError("", "--sweep", "'" + spec + "': value " + t + " is listed twice for key '" + axis.key + "'");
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
    throw InputError("", "--shard", "'" + spec + "': expected I/N with integers 0 <= I < N (e.g. 0/4 ... 3/4)");
  Shard s;
  s.index = std::stoi(a);
  s.count = std::stoi(b);
  if (s.count < 1) throw InputError("", "--shard", "'" + spec + "': the shard count N must be >= 1");
  if (s.index >= s.count)
    throw InputError("", "--shard", "'" + spec + "': the shard index I must be in [0, N) = [0, " + std::to_string(s.count) +
                     ") (shards are numbered from 0)");
  return s;
}

json trial_scenario_json(const json& scenario, const json& parameters, std::uint64_t seed, bool trajectory) {
  json j = scenario;
  set_dotted(&j, "simulation.seed", seed);
  set_dotted(&j, "simulation.record_trajectory", trajectory);
  for (auto it = parameters.begin(); it != parameters.end(); ++it) set_dotted(&j, it.key(), it.value());
  return j;
}

std::string result_status(const Result& r) {
  switch (r.failure.stage) {
    case Stage::kPlan: return "plan_failed";
    case Stage::kStart: return "start_blocked";
    case Stage::kApproach: return "approach_failed";
    default: break;
  }
  if (r.simulation) return control::to_string(r.simulation->outcome.status);
  return to_string(r.plan.status);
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

// The batch's header line (BatchHeader, the one writer of it).
json header_json(const json& scenario, const std::string& file, const std::vector<std::string>& sweep_keys) {
  BatchHeader h;
  h.fingerprint = scenario_fingerprint(scenario);
  h.scenario_file = file;
  h.scenario = scenario;
  h.sweep_keys = sweep_keys;
  return to_json(h);
}

// The sweep combinations (first axis slowest) and the sorted swept keys; throws InputError on overlaps.
std::vector<json> sweep_combinations(const std::vector<SweepAxis>& sweeps, std::vector<std::string>* keys) {
  for (const auto& ax : sweeps) {
    if (ax.values.empty()) throw InputError("", "--sweep " + ax.key, "no values");
    for (const auto& k : *keys) {
      if (k == ax.key) throw InputError("", "--sweep " + ax.key, "the key is swept twice (give all values in one --sweep)");
      if (ax.key.rfind(k + ".", 0) == 0 || k.rfind(ax.key + ".", 0) == 0)
        throw InputError("", "--sweep " + ax.key, "overlaps --sweep " + k + " (one is inside the other)");
    }
    keys->push_back(ax.key);
  }
  std::sort(keys->begin(), keys->end());
  std::vector<json> combos(1, json::object());
  for (const auto& ax : sweeps) {
    std::vector<json> next;
    for (const auto& c : combos)
      for (const auto& v : ax.values) {
        json p = c;
        p[ax.key] = v;
        next.push_back(std::move(p));
      }
    combos = std::move(next);
  }
  return combos;
}

std::string shard_text(const Shard& s) { return std::to_string(s.index) + "/" + std::to_string(s.count); }

}  // namespace

std::set<std::string> MemorySink::open(const json& h) {
  header = h;
  std::set<std::string> done;
  for (const auto& l : lines) done.insert(trial_key(l));
  return done;
}

void MemorySink::write(const json& line) { lines.push_back(line); }

namespace {

std::optional<double> rounded(const std::optional<double>& v) {
  return v ? std::optional<double>(round6(*v)) : std::nullopt;
}

// The outcome figures of a run whose closed loop started.
void add_outcome(const Result& r, bool trajectory, TrialRecord* l) {
  const control::Outcome& o = r.simulation->outcome;
  if (!o.reason.empty()) l->reason = o.reason;
  l->time_to_goal = rounded(o.time_to_goal);
  l->final_goal_distance = round6(o.final_goal_distance);
  l->final_offset_distance = round6(o.final_offset_distance);
  l->min_offset_distance = round6(std::isfinite(o.min_offset_distance) ? o.min_offset_distance : o.final_offset_distance);
  l->max_spread = round6(o.max_spread);
  l->min_herder_separation = round6(o.min_herder_separation);
  double total = 0.0;
  for (double d : o.herder_distance) total += d;
  l->mean_herder_distance = round6(o.herder_distance.empty() ? 0.0 : total / o.herder_distance.size());
  l->simulated_time = round6(o.time);
  l->steps = o.steps;
  TrialCollisions& n = l->collisions.emplace();
  if (r.simulation->monitored) {
    const CollisionSummary& c = r.simulation->collisions;
    n.herd = static_cast<std::uint64_t>(c.herd_collisions);
    n.herders = static_cast<std::uint64_t>(c.herder_collisions);
    l->min_clearance = TrialClearance{rounded(c.herd_clearance), rounded(c.herder_clearance)};
  }
  if (control::vehicle_features_on(r.scenario.model.herders))  // docs/vehicles.md; absent otherwise
    l->safety_interventions = o.safety_interventions;
  // Body contacts between herders and with sheep are counted in every run (docs/closed_loop.md).
  n.herder_herder = o.herder_contacts;
  n.herder_sheep = o.sheep_contacts;
  if (!trajectory) return;
  TrialTrajectory& t = l->trajectory.emplace();
  t.sample_interval = r.scenario.model.sim.sample_interval;
  for (std::size_t k = 0; k < o.trajectory.t.size(); ++k) {
    t.t.push_back(round6(o.trajectory.t[k]));
    t.offset_distance.push_back(round6(o.trajectory.offset_distance[k]));
  }
}

}  // namespace

TrialRecord trial_record(const Result& r, int trial, std::uint64_t seed, const json& parameters, bool trajectory) {
  TrialRecord l;
  l.trial = static_cast<std::uint64_t>(trial);
  l.seed = seed;
  l.parameters = parameters;
  l.status = result_status(r);
  if (r.failure.stage != Stage::kNone)
    l.failure = TrialFailure{to_string(r.failure.stage), r.failure.reason, r.failure.message};
  if (r.simulation && r.simulation->started) {
    add_outcome(r, trajectory, &l);
    return l;
  }
  l.reason = r.failure.message;
  l.final_goal_distance = round6((control::herd_mean(r.scenario.sheep) - r.scenario.mission.goal).norm());
  return l;
}

json batch_line(const Result& r, int trial, std::uint64_t seed, const json& parameters, bool trajectory) {
  return to_json(trial_record(r, trial, seed, parameters, trajectory));
}

json run_trial(const BatchSpec& spec, const json& parameters, int trial, WorldCache& worlds,
               const std::atomic<bool>* cancel) {
  // The scenario is parsed once, as the trial's: the base seed is read from its simulation section alone.
  const std::uint64_t base = scenario_seed(spec.scenario, spec.scenario_file);
  const std::uint64_t seed = trial_seed(base, static_cast<std::uint64_t>(trial));
  Scenario sc =
      parse_trial(trial_scenario_json(spec.scenario, parameters, seed, spec.trajectory), spec.scenario_file, parameters);
  // One trial per thread: an auto simulation.threads runs each trial on its own thread (results are the same).
  if (sc.model.sim.threads == 0) sc.model.sim.threads = 1;
  const auto t0 = std::chrono::steady_clock::now();
  RunOptions opt;
  opt.cancel = cancel;
  const Result r = run_mission(sc, worlds, opt);
  TrialRecord line = trial_record(r, trial, seed, parameters, spec.trajectory);
  if (spec.success_flags) {
    const bool ran = r.simulation && r.simulation->started;
    const control::Outcome* o = ran ? &r.simulation->outcome : nullptr;
    line.held = TrialHeld{o && o->final_offset_distance <= sc.model.sim.goal_tolerance, o && o->final_all_in_goal};
  }
  if (spec.timing) line.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return to_json(line);
}

namespace {

// Runs `pending` tasks on `jobs` threads, writing each line to the sink; returns the number written.
struct Task {
  std::size_t combo;
  int trial;
};
std::size_t run_tasks(const BatchSpec& spec, const std::vector<json>& combos, const std::vector<Task>& pending,
                      ResultSink& sink, WorldCache& worlds, const BatchControl& control) {
  const unsigned hw = std::thread::hardware_concurrency();
  std::size_t jobs = control.jobs > 0 ? static_cast<std::size_t>(control.jobs) : std::max(1u, hw);
  jobs = std::max<std::size_t>(1, std::min(jobs, pending.size()));
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex write_mutex;
  std::size_t finished = 0;
  std::exception_ptr failure;
  auto cancelled = [&] { return control.cancel && control.cancel->load(); };
  auto worker = [&] {
    while (!stop.load() && !cancelled()) {
      const std::size_t k = next.fetch_add(1);
      if (k >= pending.size()) return;
      try {
        const json line = run_trial(spec, combos[pending[k].combo], pending[k].trial, worlds, control.cancel);
        if (line.value("status", "") == "cancelled") return;  // not recorded: a resumed batch runs it again
        std::lock_guard<std::mutex> lock(write_mutex);
        sink.write(line);
        ++finished;
        if (control.progress) control.progress(finished, pending.size());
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
  if (failure) std::rethrow_exception(failure);
  return finished;
}

}  // namespace

BatchReport run_batch(const BatchSpec& spec, ResultSink& sink, WorldCache& worlds, const BatchControl& control) {
  BatchReport report;
  if (spec.trials < 1) throw InputError("", "--trials", "must be >= 1, got " + std::to_string(spec.trials));
  if (control.jobs < 0)
    throw InputError("", "--jobs", "must be >= 0 (0 = one per hardware thread), got " + std::to_string(control.jobs));
  if (spec.shard.count < 1 || spec.shard.index < 0 || spec.shard.index >= spec.shard.count)
    throw InputError("", "--shard", shard_text(spec.shard) + ": expected 0 <= I < N");
  const Scenario base = parse_scenario(spec.scenario, spec.scenario_file);
  std::vector<std::string> sweep_keys;
  const std::vector<json> combos = sweep_combinations(spec.sweeps, &sweep_keys);
  // Every combination is checked now, with the seed of trial 0, and its world loaded: nothing is written when
  // any of them is bad.
  std::set<std::string> seen_warnings;
  for (const auto& params : combos) {
    json j;
    try {
      j = trial_scenario_json(spec.scenario, params, trial_seed(base_seed(base), 0), spec.trajectory);
    } catch (const Error& e) {
      throw InputError(e.in_file(spec.scenario_file));
    }
    const Scenario sc = parse_trial(j, spec.scenario_file, params);
    worlds.get(sc);
    for (const auto& w : sc.warnings)
      if (seen_warnings.insert(w).second) report.warnings.push_back(w);
  }
  report.tasks = combos.size() * static_cast<std::size_t>(spec.trials);
  const std::set<std::string> done = sink.open(header_json(spec.scenario, spec.scenario_file, sweep_keys));
  std::vector<Task> pending;
  for (std::size_t c = 0; c < combos.size(); ++c)
    for (int i = 0; i < spec.trials; ++i) {
      const std::size_t t = c * static_cast<std::size_t>(spec.trials) + static_cast<std::size_t>(i);
      if (t % static_cast<std::size_t>(spec.shard.count) != static_cast<std::size_t>(spec.shard.index)) continue;
      ++report.in_shard;
      if (done.count(trial_key(json{{"parameters", combos[c]}, {"trial", i}}))) {
        ++report.skipped;
        continue;
      }
      pending.push_back({c, i});
    }
  try {
    report.ran = run_tasks(spec, combos, pending, sink, worlds, control);
  } catch (...) {
    try { sink.close(); } catch (...) {}  // the first failure is the one to report
    throw;
  }
  sink.close();
  report.cancelled = control.cancel && control.cancel->load() && report.ran + report.skipped < report.in_shard;
  return report;
}

}  // namespace herd::mission
