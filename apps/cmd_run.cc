// `herd run SCENARIO.json [-o RESULT.json]`: plan (unless waypoints are given), then the closed loop along the
// route with collision monitoring and replanning. The product's main job.
#include <chrono>
#include <iostream>

#include "apps/commands.h"
#include "apps/common.h"
#include "apps/mission.h"

namespace herd::app {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int run_mission(const std::string& scenario_file, const std::string& output, bool timing) {
  auto t0 = std::chrono::steady_clock::now();
  Scenario sc = load_scenario(scenario_file);
  for (const auto& w : sc.warnings) std::cerr << "herd: warning: " << w << "\n";
  const auto world = load_world(sc);
  nlohmann::json times = {{"load", seconds_since(t0)}};
  auto finish = [&](nlohmann::json result) {
    if (timing) result["timing"] = times;
    write_atomic(output, dump_result(result));
  };
  t0 = std::chrono::steady_clock::now();
  const control::Vec3 start = control::herd_mean(sc.sheep);
  nlohmann::json plan;
  std::vector<control::Vec3> route;
  const double footprint = scenario_footprint(sc);
  bool planned = false;
  if (sc.waypoints_given || !world) {
    route = sc.mission.waypoints;
    route.push_back(sc.mission.goal);
    plan = skipped_plan_json(sc, sc.waypoints_given ? "waypoints given" : "no map: straight to the goal");
  } else {
    const planning::PlanResult res = planning::plan(*world, plan_request(sc, start, footprint));
    plan = plan_json(sc, res);
    if (!timing) plan.erase("planning_time");
    times["plan"] = seconds_since(t0);
    if (res.status != planning::PlanStatus::kExact) {
      finish(result_json(sc, plan, std::nullopt));
      std::cerr << "herd: no route: " << res.message << "\n";
      return kMissionFailed;
    }
    route = res.waypoints;
    planned = true;
  }
  ClosedLoopOptions opt;
  if (world) {
    const std::string why = check_start(sc, *world);
    if (!why.empty()) {
      plan["start_check"] = why;
      nlohmann::json sim = {{"status", "collision"}, {"reason", why}};
      finish(result_json(sc, plan, sim));
      std::cerr << "herd: " << why << "\n";
      return kMissionFailed;
    }
    nlohmann::json approach;
    const std::string no_way = plan_approach(sc, *world, &opt.approach, &approach);
    if (!no_way.empty()) {
      plan["approach_failure"] = no_way;
      finish(result_json(sc, plan, std::nullopt));
      std::cerr << "herd: " << no_way << "\n";
      return kMissionFailed;
    }
  }
  size_run(&sc, route, planned);
  opt.planned_route = planned;
  opt.footprint = footprint;
  t0 = std::chrono::steady_clock::now();
  const ClosedLoopReport rep = run_closed_loop(sc, world.get(), route, opt);
  times["simulate"] = seconds_since(t0);
  finish(result_json(sc, plan, closed_loop_json(sc, rep)));
  const bool ok = rep.outcome.status == control::RunStatus::kReachedGoal && rep.collisions.herd_collisions == 0 &&
                  rep.collisions.herder_collisions == 0;
  return ok ? kOk : kMissionFailed;
}

void add_run_command(CLI::App& app, CommandRunner& runner) {
  set_map_trial_runner(run_map_trial);  // `herd batch` of map scenarios runs the same closed loop
  auto* cmd = app.add_subcommand("run", "Plan a route through the map, then simulate the herders driving the herd along it");
  auto scenario = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>("-");
  auto no_timing = std::make_shared<bool>(false);
  cmd->add_option("scenario", *scenario, "Scenario JSON (docs/scenario.md)")->required();
  cmd->add_option("-o,--output", *output, "Result JSON path (default: stdout)");
  cmd->add_flag("--no-timing", *no_timing, "Leave wall-clock figures out, so that reruns give byte-identical JSON");
  cmd->callback([&runner, scenario, output, no_timing] {
    runner = [scenario, output, no_timing] { return run_mission(*scenario, *output, !*no_timing); };
  });
}

}  // namespace herd::app
