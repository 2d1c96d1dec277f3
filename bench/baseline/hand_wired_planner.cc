// The hand-wired baseline of issue 12: what a MoveIt-style user writes to plan a disc through a ROS map with
// OMPL and FCL, without herd. Reads the map_server YAML + PGM, puts every blocking cell into an octomap::OcTree
// wrapped as an fcl::OcTree, runs OMPL RRTConnect in R^2 with an FCL sphere-vs-octree validity checker and
// motion checks every half cell, simplifies the path and prints the waypoints.
//
//   hand_wired_planner MAP.yaml SX SY GX GY RADIUS [SEED] [TIME_LIMIT]
//
// Prints "length L" and one "x y" line per waypoint; exit 0 when an exact solution was found, 1 otherwise.
// Unknown cells (between free_thresh and occupied_thresh) block, as in herd's default policy, so that both solve
// the same problem. Used by bench/baseline/compare.sh; not linked with any herd library.
#include <fcl/fcl.h>
#include <fcl/geometry/octree/octree.h>
#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

struct Map {
  int width{0}, height{0};
  double resolution{0.05};
  double ox{0.0}, oy{0.0};
  std::vector<bool> blocked;  // row 0 = bottom (y grows upwards)
};

// Minimal binary/ASCII PGM reader (P5/P2, 8 or 16 bit, comment lines).
std::vector<int> read_pgm(const std::string& path, int& w, int& h, int& maxval) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t pos = 0;
  auto token = [&]() {
    while (pos < bytes.size()) {
      if (std::isspace(static_cast<unsigned char>(bytes[pos]))) {
        ++pos;
      } else if (bytes[pos] == '#') {
        while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
      } else {
        break;
      }
    }
    const std::size_t b = pos;
    while (pos < bytes.size() && !std::isspace(static_cast<unsigned char>(bytes[pos]))) ++pos;
    return bytes.substr(b, pos - b);
  };
  const std::string magic = token();
  w = std::stoi(token());
  h = std::stoi(token());
  maxval = std::stoi(token());
  std::vector<int> px(static_cast<std::size_t>(w) * h);
  if (magic == "P5") {
    ++pos;
    const int bpp = maxval > 255 ? 2 : 1;
    for (std::size_t i = 0; i < px.size(); ++i) {
      const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + pos + i * bpp);
      px[i] = bpp == 2 ? (p[0] << 8) | p[1] : p[0];
    }
  } else if (magic == "P2") {
    for (auto& v : px) v = std::stoi(token());
  } else {
    throw std::runtime_error(path + ": not a PGM");
  }
  return px;
}

Map read_map(const std::string& yaml_path) {
  const YAML::Node y = YAML::LoadFile(yaml_path);
  Map m;
  m.resolution = y["resolution"].as<double>();
  m.ox = y["origin"][0].as<double>();
  m.oy = y["origin"][1].as<double>();
  const bool negate = y["negate"].as<int>() != 0;
  const double occ = y["occupied_thresh"].as<double>(), fre = y["free_thresh"].as<double>();
  std::string image = y["image"].as<std::string>();
  if (image.empty() || image[0] != '/') {
    const std::size_t slash = yaml_path.find_last_of('/');
    if (slash != std::string::npos) image = yaml_path.substr(0, slash + 1) + image;
  }
  int maxval = 255;
  const std::vector<int> px = read_pgm(image, m.width, m.height, maxval);
  m.blocked.assign(px.size(), false);
  for (int r = 0; r < m.height; ++r)
    for (int c = 0; c < m.width; ++c) {
      const double v = static_cast<double>(px[static_cast<std::size_t>(r) * m.width + c]) / maxval;
      const double p = negate ? v : 1.0 - v;
      const bool free = p < fre;
      (void)occ;  // occupied (p > occ) and unknown (between the thresholds) both block
      m.blocked[static_cast<std::size_t>(m.height - 1 - r) * m.width + c] = !free;
    }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 7) {
    std::cerr << "usage: hand_wired_planner MAP.yaml SX SY GX GY RADIUS [SEED] [TIME_LIMIT]\n";
    return 2;
  }
  const std::string yaml_path = argv[1];
  const double sx = std::atof(argv[2]), sy = std::atof(argv[3]), gx = std::atof(argv[4]), gy = std::atof(argv[5]);
  const double radius = std::atof(argv[6]);
  const unsigned long seed = argc > 7 ? std::strtoul(argv[7], nullptr, 10) : 1;
  const double time_limit = argc > 8 ? std::atof(argv[8]) : 2.0;

  const Map map = read_map(yaml_path);

  // Every blocking cell into an OcTree (cell (i, j) at its centre, z = 0), wrapped for FCL.
  auto tree = std::make_shared<octomap::OcTree>(map.resolution);
  for (int j = 0; j < map.height; ++j)
    for (int i = 0; i < map.width; ++i)
      if (map.blocked[static_cast<std::size_t>(j) * map.width + i])
        tree->updateNode(octomap::point3d(static_cast<float>(map.ox + (i + 0.5) * map.resolution),
                                          static_cast<float>(map.oy + (j + 0.5) * map.resolution), 0.0f),
                         true);
  auto octree = std::make_shared<fcl::OcTreed>(tree);
  fcl::CollisionObjectd map_object(octree, fcl::Transform3d::Identity());
  map_object.computeAABB();
  auto sphere = std::make_shared<fcl::Sphered>(radius);

  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed == 0 ? 1 : seed));
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, map.ox);
  bounds.setHigh(0, map.ox + map.width * map.resolution);
  bounds.setLow(1, map.oy);
  bounds.setHigh(1, map.oy + map.height * map.resolution);
  space->setBounds(bounds);
  og::SimpleSetup ss(space);
  ss.setStateValidityChecker([&](const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = fcl::Vector3d(v->values[0], v->values[1], 0.0);
    fcl::CollisionObjectd ball(sphere, tf);
    fcl::CollisionRequestd req;
    fcl::CollisionResultd res;
    fcl::collide(&map_object, &ball, req, res);
    return !res.isCollision();
  });
  ss.getSpaceInformation()->setStateValidityCheckingResolution(0.5 * map.resolution / space->getMaximumExtent());
  ob::ScopedState<> start(space), goal(space);
  start[0] = sx;
  start[1] = sy;
  goal[0] = gx;
  goal[1] = gy;
  ss.setStartAndGoalStates(start, goal);
  ss.setPlanner(std::make_shared<og::RRTConnect>(ss.getSpaceInformation()));
  const ob::PlannerStatus status = ss.solve(time_limit);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    std::cout << "no exact solution: " << status.asString() << "\n";
    return 1;
  }
  ss.simplifySolution();
  const og::PathGeometric& path = ss.getSolutionPath();
  std::ostringstream out;
  out << "length " << path.length() << "\n";
  for (std::size_t i = 0; i < path.getStateCount(); ++i) {
    const auto* v = path.getState(static_cast<unsigned int>(i))->as<ob::RealVectorStateSpace::StateType>();
    out << v->values[0] << " " << v->values[1] << "\n";
  }
  std::cout << out.str();
  return 0;
}
