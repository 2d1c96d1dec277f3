// A downstream project using the installed herd::control, herd::maps and herd::planning.
#include <control/speed_map.h>
#include <maps/world.h>
#include <planning/planner.h>

#include <iostream>

int main(int argc, char** argv) {
  const herd::control::SpeedMap map(2, 4, 1.0, 1.0);
  std::cout << "vmax " << map.max_speed() << "\n";
  if (argc > 1) {
    const auto world = herd::maps::World::load(argv[1]);
    herd::planning::PlanRequest req;
    req.start = Eigen::Vector3d(4, 15, 0);
    req.goal = Eigen::Vector3d(36, 15, 0);
    req.footprint_radius = 1.0;
    const auto res = herd::planning::plan(*world, req);
    std::cout << "route " << herd::planning::to_string(res.status) << "\n";
    if (res.status != herd::planning::PlanStatus::kExact) return 1;
  }
  return map.max_speed() == 4.0 ? 0 : 1;
}
