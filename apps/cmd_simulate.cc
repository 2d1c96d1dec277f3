// `herd simulate SCENARIO.json [-o RESULT.json]`: the closed loop only, to the goal or along the waypoints (on
// a map with the same collision monitoring as `herd run`, but no planning).
#include "apps/commands.h"
#include "apps/mission_cli.h"

namespace herd::app {

void add_simulate_command(CLI::App& app, CommandRunner& runner) {
  auto* cmd = app.add_subcommand("simulate", "Closed loop only: drive the herd to the goal (or along the scenario's waypoints)");
  auto scenario = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>("-");
  cmd->add_option("scenario", *scenario, "Scenario JSON (docs/scenario.md)")->required();
  cmd->add_option("-o,--output", *output, "Result JSON path (default: stdout)");
  cmd->callback([&runner, scenario, output] {
    runner = [scenario, output] {
      RunOptions opt;
      opt.plan = false;
      return run_mission_command(*scenario, *output, opt, "simulate");
    };
  });
}

}  // namespace herd::app
