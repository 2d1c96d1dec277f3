// A downstream project using the installed package alone: find_package(herd), then a planned closed-loop mission
// on a shipped real map and a 4-trial batch through the library API (herd::mission), checking the typed results.
#include <herd/control/speed_map.h>
#include <herd/maps/world.h>
#include <herd/mission/batch.h>
#include <herd/mission/run.h>
#include <herd/planning/planner.h>
#include <herd/render/render.h>

#include <iostream>

namespace hm = herd::mission;

int fail(const std::string& what) {
  std::cerr << "consumer: " << what << "\n";
  return 1;
}

int main(int argc, char** argv) {
  const herd::control::SpeedMap map(2, 4, 1.0, 1.0);
  std::cout << "vmax " << map.max_speed() << "\n";
  if (argc < 2) return fail("usage: consumer SCENARIO.json");
  // One mission: plan on the map, then the monitored closed loop along the route.
  const hm::Scenario sc = hm::load_scenario(argv[1]);
  hm::WorldCache worlds;
  const hm::Result r = hm::run_mission(sc, worlds);
  std::cout << "route " << hm::to_string(r.plan.status) << "\n";
  if (r.plan.status != hm::PlanStatus::kExact || r.plan.waypoints.size() < 2) return fail("no exact route");
  if (!r.ok() || !r.simulation) return fail("mission failed: " + r.failure.message);
  const auto& sim = *r.simulation;
  if (!sim.monitored || sim.collisions.herd_collisions + sim.collisions.herder_collisions != 0)
    return fail("collisions on the way");
  if (!(sim.collisions.herder_clearance && *sim.collisions.herder_clearance > 0.0)) return fail("no clearance");
  const double to_goal = (sim.outcome.trajectory.herd.back()[0] - sc.mission.goal).norm();
  if (!(to_goal < sc.model.controller.offset + sc.model.sim.goal_tolerance + 1e-9)) return fail("herd not at the goal");
  if (hm::to_json(r)["simulation"]["status"] != "reached_goal") return fail("JSON disagrees with the typed result");
  const std::string svg = herd::render::render_result_svg(r).svg;
  if (svg.find("<svg") == std::string::npos || svg.find("</svg>") == std::string::npos) return fail("no picture");
  std::cout << "mission reached_goal in " << *sim.outcome.time_to_goal << " s\n";
  // A 4-trial batch into memory; each line must be what run_mission gives for that trial's seed.
  hm::BatchSpec spec;
  spec.scenario = nlohmann::json::parse(R"({"dimension": 2, "goal": {"position": [0, 0]},
      "herd": {"count": 1, "box": {"min": [-5, -5], "max": [5, 5]}}, "herders": {"count": 4},
      "simulation": {"duration": 120, "seed": 5}})");
  spec.scenario_file = "inline.json";
  spec.trials = 4;
  hm::MemorySink sink;
  const hm::BatchReport rep = hm::run_batch(spec, sink, worlds);
  if (rep.ran != 4 || sink.lines.size() != 4) return fail("batch did not run 4 trials");
  for (const auto& line : sink.lines) {
    const int i = line["trial"].get<int>();
    nlohmann::json j = spec.scenario;
    j["simulation"]["seed"] = hm::trial_seed(5, static_cast<std::uint64_t>(i));
    j["simulation"]["record_trajectory"] = false;
    const hm::Result t = hm::run_mission(hm::parse_scenario(j, spec.scenario_file), worlds);
    if (line["status"] != herd::control::to_string(t.simulation->outcome.status)) return fail("batch line status");
    if (line["final_offset_distance"] != hm::round6(t.simulation->outcome.final_offset_distance))
      return fail("batch line metrics differ from run_mission");
  }
  std::cout << "batch 4 trials\n";
  return map.max_speed() == 4.0 ? 0 : 1;
}
