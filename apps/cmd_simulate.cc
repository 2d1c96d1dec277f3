// `herd simulate SCENARIO.json [-o RESULT.json]`: the closed loop in free space, to the goal or along waypoints.
#include <iostream>

#include "apps/commands.h"
#include "apps/common.h"
#include "apps/result.h"
#include "apps/scenario.h"
#ifdef HERD_HAVE_PLANNING
#include "apps/mission.h"
#endif

namespace herd::app {

void add_simulate_command(CLI::App& app, CommandRunner& runner) {
  auto* cmd = app.add_subcommand("simulate", "Closed loop only: drive the herd to the goal (or along the scenario's waypoints)");
  auto scenario = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>("-");
  cmd->add_option("scenario", *scenario, "Scenario JSON (docs/scenario.md)")->required();
  cmd->add_option("-o,--output", *output, "Result JSON path (default: stdout)");
  cmd->callback([&runner, scenario, output] {
    runner = [scenario, output] {
      Scenario sc = load_scenario(*scenario);
      for (const auto& w : sc.warnings) std::cerr << "herd: warning: " << w << "\n";
#ifdef HERD_HAVE_PLANNING
      if (sc.map) {
        // On a map: no planning, but the same collision monitoring as `herd run`.
        const auto world = load_world(sc);
        std::vector<control::Vec3> route = sc.mission.waypoints;
        route.push_back(sc.mission.goal);
        nlohmann::json plan = skipped_plan_json(sc, sc.waypoints_given ? "waypoints given" : "simulate does not plan");
        const std::string why = check_start(sc, *world);
        if (!why.empty()) {
          write_atomic(*output, dump_result(result_json(sc, plan, nlohmann::json{{"status", "collision"}, {"reason", why}})));
          std::cerr << "herd: " << why << "\n";
          return kMissionFailed;
        }
        ClosedLoopOptions opt;
        nlohmann::json approach;
        const std::string no_way = plan_approach(sc, *world, &opt.approach, &approach);
        if (!no_way.empty()) {
          plan["approach_failure"] = no_way;
          write_atomic(*output, dump_result(result_json(sc, plan, std::nullopt)));
          std::cerr << "herd: " << no_way << "\n";
          return kMissionFailed;
        }
        const ClosedLoopReport rep = run_closed_loop(sc, world.get(), route, opt);
        write_atomic(*output, dump_result(result_json(sc, plan, closed_loop_json(sc, rep))));
        return rep.outcome.status == control::RunStatus::kReachedGoal ? kOk : kMissionFailed;
      }
#else
      if (sc.map) throw InputError(*scenario + ": key 'map': this build has no maps/planning library");
#endif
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
