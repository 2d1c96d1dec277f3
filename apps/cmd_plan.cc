// `herd plan SCENARIO.json [-o PLAN.json]`: a route for the herd footprint, no simulation.
#include <iostream>

#include "apps/commands.h"
#include "apps/common.h"
#include "apps/mission.h"

namespace herd::app {

void add_plan_command(CLI::App& app, CommandRunner& runner) {
  auto* cmd = app.add_subcommand("plan", "Plan a route for the herd and its herder ring through the scenario's map");
  auto scenario = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>("-");
  auto no_timing = std::make_shared<bool>(false);
  cmd->add_option("scenario", *scenario, "Scenario JSON with a map (docs/scenario.md)")->required();
  cmd->add_option("-o,--output", *output, "Result JSON path (default: stdout)");
  cmd->add_flag("--no-timing", *no_timing, "Leave wall-clock figures out, so that reruns give byte-identical JSON");
  cmd->callback([&runner, scenario, output, no_timing] {
    runner = [scenario, output, no_timing] {
      Scenario sc = load_scenario(*scenario);
      for (const auto& w : sc.warnings) std::cerr << "herd: warning: " << w << "\n";
      if (!sc.map) throw InputError(*scenario + ": key 'map': herd plan needs a map (free space needs no route)");
      const auto world = load_world(sc);
      const double footprint = scenario_footprint(sc);
      const planning::PlanResult res = planning::plan(*world, plan_request(sc, control::herd_mean(sc.sheep), footprint));
      nlohmann::json plan = plan_json(sc, res);
      if (*no_timing) plan.erase("planning_time");
      write_atomic(*output, dump_result(result_json(sc, plan, std::nullopt)));
      return res.status == planning::PlanStatus::kExact ? kOk : kMissionFailed;
    };
  });
}

}  // namespace herd::app
