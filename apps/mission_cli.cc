#include "apps/mission_cli.h"

#include <iostream>

namespace herd::app {

int run_mission_command(const std::string& scenario_file, const std::string& output, RunOptions options,
                        const char* label) {
  refuse_output_over_input(output, {scenario_file});
  const Scenario sc = load_scenario(scenario_file);
  for (const auto& w : sc.warnings) print_line("herd: warning: " + w);
  if (options.plan_only && !sc.map)
    throw InputError(scenario_file, "map", "herd plan needs a map (free space needs no route)");
  WorldCache worlds;
  Progress progress(label, 100.0);  // percent of the time limit (run_mission sizes it to the route)
  options.progress = [&progress](double t, double duration) { progress.update(100.0 * t / duration); };
  install_interrupt_handler();
  options.cancel = interrupt_flag();
  const Result result = run_mission(sc, worlds, options);
  progress.finish();
  write_atomic(output, dump_result(to_json(result)));
  if (result.simulation && result.simulation->outcome.status == control::RunStatus::kCancelled) {
    print_line("herd: interrupted: " + result.simulation->outcome.reason + " (partial result written)");
    return kInterrupted;
  }
  if (result.failure.stage == Stage::kPlan && result.plan.reason == "cancelled") {
    print_line("herd: interrupted: planning cancelled (partial result written)");
    return kInterrupted;
  }
  const Stage stage = result.failure.stage;
  if (stage == Stage::kNone) return kOk;
  if (stage != Stage::kSimulation) print_line(std::string("herd: ") + to_string(stage) + ": " + result.failure.message);
  return kMissionFailed;
}

}  // namespace herd::app
