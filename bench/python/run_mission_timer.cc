// Times mission::run_mission on a scenario in-process (world loaded once, as herd.run's cache does): prints the
// smallest wall time and the smallest process CPU time of N runs [s], and the trajectory samples of the last run.
// Usage: run_mission_timer SCENARIO.json [N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include "herd/mission/run.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: run_mission_timer SCENARIO.json [N]\n");
    return 2;
  }
  const int n = argc > 2 ? std::max(1, std::stoi(argv[2])) : 9;
  namespace hm = herd::mission;
  const hm::Scenario sc = hm::load_scenario(argv[1]);
  hm::WorldCache worlds;
  const auto world = worlds.get(sc);
  std::vector<double> t, cpu;
  std::size_t samples = 0;
  for (int i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    const hm::Result r = hm::run_mission(sc, world.get());
    cpu.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    samples = r.simulation ? r.simulation->outcome.trajectory.t.size() : 0;
  }
  std::sort(t.begin(), t.end());
  std::sort(cpu.begin(), cpu.end());
  std::printf("%.9f %.9f %zu\n", t.front(), cpu.front(), samples);
  return 0;
}
