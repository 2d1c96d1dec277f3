// The default near-shortest route under herd noise (docs/planning.md): over 60 seeded trials of the shipped
// room-noisy scenario, the closed loop collides no more often than it did on the OMPL route it had before the
// default changed (RRTConnect, planner.margin 0.3).
#include <gtest/gtest.h>

#include <string>

#include "herd/mission/batch.h"
#include "herd/mission/io.h"
#include "herd/mission/run.h"

namespace herd::mission {
namespace {

struct Tally {
  int collisions{0}, reached{0};
};

Tally run_trials(const nlohmann::json& overrides, int trials) {
  const std::string file = std::string(HERD_DATA_DIR) + "/scenarios/room-noisy.json";
  BatchSpec spec;
  spec.scenario = read_json_file(file);
  spec.scenario_file = file;
  spec.trials = trials;
  for (const auto& [key, value] : overrides.items()) spec.sweeps.push_back({key, {value}});
  MemorySink sink;
  WorldCache worlds;
  BatchControl control;
  control.jobs = 2;
  run_batch(spec, sink, worlds, control);
  Tally t;
  for (const auto& line : sink.lines) {
    t.collisions += line["status"] == "collision";
    t.reached += line["status"] == "reached_goal";
  }
  return t;
}

TEST(NoisyRoom, ShortestRouteCollidesNoMoreOftenThanTheOmplRouteBefore) {
  const Tally now = run_trials(nlohmann::json::object(), 60);
  const Tally before = run_trials({{"planner.shortest", false}, {"planner.margin", 0.3}}, 60);
  EXPECT_EQ(now.collisions + now.reached, 60);
  EXPECT_LE(now.collisions, before.collisions) << "before: " << before.collisions << " of 60";
  EXPECT_GE(now.reached, 57);  // 2 of 100 collided when measured (docs/planning.md)
}

}  // namespace
}  // namespace herd::mission
