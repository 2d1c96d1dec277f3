// `herd run SCENARIO.json [-o RESULT.json]`: plan (unless waypoints are given), then the closed loop along the
// route with collision monitoring and replanning: mission::run_mission. The product's main job.
#include "apps/commands.h"
#include "apps/mission_cli.h"

namespace herd::app {

void add_run_command(CLI::App& app, CommandRunner& runner) {
  auto* cmd = app.add_subcommand("run", "Plan a route through the map, then simulate the herders driving the herd along it");
  auto scenario = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>("-");
  auto no_timing = std::make_shared<bool>(false);
  cmd->add_option("scenario", *scenario, "Scenario JSON (docs/scenario.md)")->required();
  cmd->add_option("-o,--output", *output, "Result JSON path (default: stdout)");
  cmd->add_flag("--no-timing", *no_timing, "Leave wall-clock figures out, so that reruns give byte-identical JSON");
  cmd->callback([&runner, scenario, output, no_timing] {
    runner = [scenario, output, no_timing] {
      RunOptions opt;
      opt.timing = !*no_timing;
      return run_mission_command(*scenario, *output, opt, "run");
    };
  });
}

}  // namespace herd::app
