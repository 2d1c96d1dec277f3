// `herd summary RESULT.json`: three lines a person reads after a run.
#include <cmath>
#include <cstdio>
#include <optional>
#include <iostream>
#include <sstream>

#include "apps/commands.h"
#include "apps/common.h"
#include "herd/mission/result.h"

namespace herd::app {

namespace {
//! A figure with `prec` decimals; "-" when absent or not finite (a JSON null).
std::string num(std::optional<double> v, int prec = 2) {
  if (!v || !std::isfinite(*v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, *v);
  return buf;
}

// The three lines, from the typed result. The keys a result writes only in some cases are printed in those cases:
// a plan's footprint unless skipped, its length and clearance unless skipped or failed; a run whose start check
// failed has no figures.
std::string summary_text(const mission::Result& r) {
  std::ostringstream os;
  const mission::Scenario& sc = r.scenario;
  os << "scenario " << sc.name << ": " << sc.model.controller.dimension << "-D, " << sc.sheep.size() << " sheep, "
     << sc.model.herders.count << " herders, control radius " << num(sc.model.controller.radius) << " m\n";
  const mission::PlanReport& p = r.plan;
  const bool planned = p.status != mission::PlanStatus::kSkipped;
  const bool routed = planned && p.status != mission::PlanStatus::kFailed;
  os << "plan: " << mission::to_string(p.status);
  if (routed) os << ", length " << num(p.length) << " m";
  if (planned) os << ", footprint " << num(p.footprint_radius) << " m";
  if (routed) os << ", min clearance " << num(p.min_clearance) << " m";
  if (planned && p.planning_time) os << ", " << num(p.planning_time, 3) << " s";
  if (!p.reason.empty()) os << " (" << p.reason << ")";
  os << "\n";
  if (!r.simulation) return os.str() + "simulation: none\n";
  const mission::SimulationReport& s = *r.simulation;
  const control::Outcome& o = s.outcome;
  os << "simulation: " << control::to_string(o.status) << ", time to goal " << num(o.time_to_goal, 1)
     << " s, final goal distance " << num(s.started ? std::optional<double>(o.final_goal_distance) : std::nullopt)
     << " m, collisions herd " << s.collisions.herd_collisions << " / herders " << s.collisions.herder_collisions;
  if (!o.reason.empty()) os << " (" << o.reason << ")";
  os << "\n";
  return os.str();
}
}  // namespace

void add_summary_command(CLI::App& app, CommandRunner& runner) {
  auto file = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("summary", "Print a three-line summary of a result JSON");
  cmd->add_option("result", *file, "Result JSON written by run/plan/simulate")->required();
  cmd->callback([&runner, file] {
    runner = [file] {
      // The typed reader (result_from_json): every key checked, errors naming it (exit 2). A map the scenario
      // names is resolved but never opened, so a result whose map has moved still reads.
      const mission::Result r = mission::result_from_json(read_json_file(*file), *file);
      write_atomic("-", summary_text(r));  // checked: /dev/full is exit 3
      return kOk;
    };
  });
}

}  // namespace herd::app
