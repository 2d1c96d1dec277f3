// `herd simulate SCENARIO.json [-o RESULT.json]`: the closed loop in free space, to the goal or along waypoints.
#include <iostream>

#include "apps/commands.h"
#include "apps/common.h"
#include "apps/result.h"
#include "apps/scenario.h"

namespace herd::app {

void add_simulate_command(CLI::App& app, CommandRunner& runner) {
  auto* cmd = app.add_subcommand("simulate", "Closed loop only: drive the herd to the goal (or along the scenario's waypoints)");
  auto scenario = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>("-");
  cmd->add_option("scenario", *scenario, "Scenario JSON (docs/scenario.md)")->required();
  cmd->add_option("-o,--output", *output, "Result JSON path (default: stdout)");
  cmd->callback([&runner, scenario, output] {
    runner = [scenario, output] {
      const Scenario sc = load_scenario(*scenario);
      for (const auto& w : sc.warnings) std::cerr << "herd: warning: " << w << "\n";
      const control::Controller controller(sc.model);
      const control::State st = control::initial_state(sc.model, controller, sc.mission, sc.sheep, sc.herders,
                                                        sc.initial_orientation);
      Progress progress("simulate", sc.model.sim.duration);
      control::SimulateOptions opts;
      opts.progress = [&progress](double t) { progress.update(t); };
      const control::Outcome out = control::simulate(sc.model, controller, sc.mission, st, opts);
      progress.finish();
      const std::string why = sc.waypoints_given ? "waypoints given" : "no map: straight to the goal";
      const auto result = result_json(sc, skipped_plan_json(sc, why), simulation_json(sc, out));
      write_atomic(*output, dump_result(result));
      return out.status == control::RunStatus::kReachedGoal ? kOk : kMissionFailed;
    };
  });
}

}  // namespace herd::app
