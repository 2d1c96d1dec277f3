// Cost per closed-loop step of each herder vehicle model against the integrator (docs/vehicles.md): one sheep and
// m herders in free space (2-D), the step chain of herd/control/simulation.h; "realism" adds the control period, the
// measurement delay, the actuation noise and the ORCA safety layer.
#include <benchmark/benchmark.h>

#include "herd/control/simulation.h"

namespace herd::control {
namespace {

// Arg 0: vehicle (0 integrator, 1 double_integrator, 2 unicycle); arg 1: realism on; arg 2: herders m.
void BM_VehicleStep(benchmark::State& bs) {
  Model model;
  model.herders.count = static_cast<int>(bs.range(2));
  model.herders.vehicle = static_cast<VehicleKind>(bs.range(0));
  model.herders.max_speed = 5.0;
  if (bs.range(0) != 0) model.herders.max_acceleration = 4.0;
  if (bs.range(0) == 2) model.herders.max_turn_rate = 6.0;
  if (bs.range(1) != 0) {
    model.herders.control_period = 0.05;
    model.herders.measurement_delay = 0.1;
    model.herders.actuation_noise = 0.05;
    model.herders.avoidance.enabled = true;
  }
  model.sim.record_trajectory = false;
  const Controller ctrl(model);
  Mission mission;
  mission.goal = Vec3(1e6, 0, 0);  // never reached: every step is a working step
  std::vector<Vec3> dogs;
  for (int j = 0; j < model.herders.count; ++j) dogs.push_back(Vec3(-2.0 + 0.3 * j, 1.0 - 0.2 * j, 0.0));
  const State start = initial_state(model, ctrl, mission, {Vec3(0, 0, 0)}, dogs);
  State st = start;
  Workspace ws;  // the steps' scratch
  std::size_t k = 0;
  for (auto _ : bs) {
    if (++k % 20000 == 0) st = start;  // stay near the start (bounded herd history)
    step(model, ctrl, mission, &st, &ws);
    benchmark::DoNotOptimize(st.herders.data());
  }
  static const char* kNames[] = {"integrator", "double_integrator", "unicycle"};
  bs.SetLabel(std::string(kNames[bs.range(0)]) + (bs.range(1) ? " + realism" : ""));
}
BENCHMARK(BM_VehicleStep)->ArgsProduct({{0, 1, 2}, {0, 1}, {4, 16}});

}  // namespace
}  // namespace herd::control

BENCHMARK_MAIN();
