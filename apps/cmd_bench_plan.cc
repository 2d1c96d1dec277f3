// `herd bench-plan SCENARIO.json`: OMPL's benchmark tooling over several planners on the scenario's query,
// written in OMPL's .log format (ompl_benchmark_statistics.py, Planner Arena).
#include <iostream>
#include <sstream>

#include "apps/commands.h"
#include "apps/common.h"
#include "herd/mission/run.h"

namespace herd::app {

void add_bench_plan_command(CLI::App& app, CommandRunner& runner) {
  struct Args {
    std::string scenario, log{"herd-bench.log"}, planners;
    int runs{10};
    double time_limit{1.0};
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("bench-plan", "Benchmark OMPL planners on a scenario's route query (OMPL .log format)");
  cmd->add_option("scenario", a->scenario, "Scenario JSON with a map")->required();
  cmd->add_option("-o,--log", a->log, "OMPL benchmark log to write (default herd-bench.log)");
  cmd->add_option("--planners", a->planners, "Comma-separated planner names (default: HerdShortest, then all of OMPL's)");
  cmd->add_option("--runs", a->runs, "Runs per planner (default 10)")->check(CLI::Range(1, 100000));
  cmd->add_option("--time", a->time_limit, "Time limit per run [s] (default 1)")->check(CLI::PositiveNumber);
  cmd->callback([&runner, a] {
    runner = [a] {
      Scenario sc = load_scenario(a->scenario);
      if (!sc.map) throw InputError(a->scenario, "map", "bench-plan needs a map");
      const auto world = load_world(sc);
      std::vector<std::string> planners;
      if (a->planners.empty()) {
        // herd's default route planner first, then every OMPL planner on the same problem.
        planners = {"HerdShortest"};
        for (const auto& p : planning::planner_names())
          if (p != "HerdShortest") planners.push_back(p);
      } else {
        std::stringstream ss(a->planners);
        std::string p;
        while (std::getline(ss, p, ',')) planners.push_back(p);
      }
      const auto req = herd_plan_request(sc, world->resolution());  // the footprint herd run plans for
      try {
        planning::benchmark_planners(*world, req, planners, a->runs, a->time_limit, a->log);
      } catch (const InputError& e) {
        // An unknown planner, or none, is named by the option that gave it.
        if (e.key() != "planner.algorithm" && e.key() != "planners") throw;
        throw InputError("herd bench-plan", "--planners", e.rule());
      }
      StderrLine() << "herd: wrote " << a->log << " (" << planners.size() << " planners x " << a->runs
                   << " runs); summarise with ompl_benchmark_statistics.py " << a->log << "\n";
      return kOk;
    };
  });
}

}  // namespace herd::app
