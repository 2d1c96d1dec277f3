// `herd plan SCENARIO.json [-o PLAN.json]`: a route for the herd footprint, no simulation.
#include "apps/commands.h"
#include "apps/mission_cli.h"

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
      RunOptions opt;
      opt.plan_only = true;
      opt.timing = !*no_timing;
      return run_mission_command(*scenario, *output, opt, "plan");
    };
  });
}

}  // namespace herd::app
