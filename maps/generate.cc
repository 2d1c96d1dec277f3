#include "herd/maps/generate.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

namespace herd::maps {
namespace {

// Uniform in [lo, hi) from a 64-bit engine, identical on every platform.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(engine_() % n); }

 private:
  std::mt19937_64 engine_;
};

//! A bad generator parameter `key` (e.g. "door"): "generate: key 'door': RULE".
[[noreturn]] void fail(const std::string& key, const std::string& why) { throw MapError("generate", key, why); }

Scene empty_scene(const GenerateParams& p, int dim) {
  Scene s;
  s.dimension = dim;
  s.resolution = p.resolution;
  s.bounds.min = Eigen::Vector3d::Zero();
  s.bounds.max = p.size;
  if (dim == 2) s.bounds.max.z() = 0.0;
  return s;
}

Generated mid_start_goal(Scene s, int dim, double margin) {
  Generated g;
  const Eigen::Vector3d size = s.bounds.max;
  g.start = Eigen::Vector3d(margin, 0.5 * size.y(), dim == 3 ? 0.5 * size.z() : 0.0);
  g.goal = Eigen::Vector3d(size.x() - margin, 0.5 * size.y(), dim == 3 ? 0.5 * size.z() : 0.0);
  g.scene = std::move(s);
  return g;
}

double planar_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::hypot(a.x() - b.x(), a.y() - b.y()); }

// Discs/columns placed uniformly with rejection: at least `gap` apart (surface to surface) and clear of start/goal.
std::vector<Eigen::Vector3d> scatter(Random& rng, const GenerateParams& p, const Generated& g, int count) {
  std::vector<Eigen::Vector3d> centres;
  const double edge = p.radius + 0.5;
  for (int attempt = 0; attempt < 20000 && static_cast<int>(centres.size()) < count; ++attempt) {
    const Eigen::Vector3d c(rng.uniform(edge, p.size.x() - edge), rng.uniform(edge, p.size.y() - edge), 0.0);
    if (planar_distance(c, g.start) < p.keep_out + p.radius || planar_distance(c, g.goal) < p.keep_out + p.radius)
      continue;
    bool ok = true;
    for (const auto& o : centres) ok = ok && planar_distance(c, o) >= 2.0 * p.radius + p.gap;
    if (ok) centres.push_back(c);
  }
  return centres;
}

Generated pillars(const GenerateParams& p) {
  Generated g = mid_start_goal(empty_scene(p, 2), 2, p.keep_out + 0.5);
  Random rng(p.seed);
  for (const auto& c : scatter(rng, p, g, p.count < 0 ? 40 : p.count)) g.scene.spheres.push_back({c, p.radius});
  return g;
}

// A room with boxes between start and goal, every gap between boxes (and to the walls) at least `gap` wide.
Generated room(const GenerateParams& p) {
  Generated g = mid_start_goal(empty_scene(p, 2), 2, p.keep_out + 1.0);
  Random rng(p.seed);
  const int want = p.count < 0 ? 5 : p.count;
  auto clear = [&](const Box& a, const Box& b) {
    const double dx = std::max(a.min.x() - b.max.x(), b.min.x() - a.max.x());
    const double dy = std::max(a.min.y() - b.max.y(), b.min.y() - a.max.y());
    return std::max(dx, dy) >= p.gap;
  };
  for (int attempt = 0; attempt < 20000 && static_cast<int>(g.scene.boxes.size()) < want; ++attempt) {
    const double w = rng.uniform(1.5, 4.0), h = rng.uniform(1.5, 5.0);
    const double x = rng.uniform(g.start.x() + p.keep_out, g.goal.x() - p.keep_out - w);
    const double y = rng.uniform(p.gap, p.size.y() - p.gap - h);
    Box b{Eigen::Vector3d(x, y, 0.0), Eigen::Vector3d(x + w, y + h, 0.0)};
    bool ok = x > g.start.x() + p.keep_out && x + w < g.goal.x() - p.keep_out;
    for (const Box& o : g.scene.boxes) ok = ok && clear(b, o);
    if (ok) g.scene.boxes.push_back(b);
  }
  return g;
}

// A perfect maze (depth-first spanning tree) of square cells `gap` wide with walls `wall` thick.
Generated maze(const GenerateParams& p) {
  const double pitch = p.gap + p.wall;
  const double fx = std::floor((p.size.x() - p.wall) / pitch), fy = std::floor((p.size.y() - p.wall) / pitch);
  if (fx * fy > 1e6) fail("gap", "maze: more than 10^6 maze cells; use a wider gap");
  const int cx = static_cast<int>(fx), cy = static_cast<int>(fy);
  if (cx < 2 || cy < 1) fail("size", "maze: size too small for corridors of width gap + wall");
  GenerateParams q = p;
  q.size.x() = cx * pitch + p.wall;
  q.size.y() = cy * pitch + p.wall;
  Generated g;
  g.scene = empty_scene(q, 2);
  auto centre = [&](int i, int j) {
    return Eigen::Vector3d(p.wall + (i + 0.5) * p.gap + i * p.wall, p.wall + (j + 0.5) * p.gap + j * p.wall, 0.0);
  };
  g.start = centre(0, cy / 2);
  g.goal = centre(cx - 1, cy / 2);
  // open_e[i][j]: passage from (i, j) to (i + 1, j); open_n: to (i, j + 1).
  std::vector<char> open_e(static_cast<std::size_t>(cx * cy), 0), open_n(static_cast<std::size_t>(cx * cy), 0),
      seen(static_cast<std::size_t>(cx * cy), 0);
  Random rng(p.seed);
  std::vector<std::pair<int, int>> stack{{0, 0}};
  seen[0] = 1;
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    std::vector<int> dirs;
    const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
    for (int d = 0; d < 4; ++d) {
      const int a = i + di[d], b = j + dj[d];
      if (a >= 0 && b >= 0 && a < cx && b < cy && !seen[static_cast<std::size_t>(a + cx * b)]) dirs.push_back(d);
    }
    if (dirs.empty()) {
      stack.pop_back();
      continue;
    }
    const int d = dirs[rng.below(dirs.size())];
    const int a = i + di[d], b = j + dj[d];
    if (d == 0) open_e[static_cast<std::size_t>(i + cx * j)] = 1;
    if (d == 1) open_e[static_cast<std::size_t>(a + cx * b)] = 1;
    if (d == 2) open_n[static_cast<std::size_t>(i + cx * j)] = 1;
    if (d == 3) open_n[static_cast<std::size_t>(a + cx * b)] = 1;
    seen[static_cast<std::size_t>(a + cx * b)] = 1;
    stack.push_back({a, b});
  }
  auto wall_box = [&](double x0, double y0, double x1, double y1) {
    g.scene.boxes.push_back({Eigen::Vector3d(x0, y0, 0.0), Eigen::Vector3d(x1, y1, 0.0)});
  };
  for (int j = 0; j < cy; ++j)
    for (int i = 0; i + 1 < cx; ++i)
      if (!open_e[static_cast<std::size_t>(i + cx * j)]) {
        const double x = (i + 1) * pitch;
        wall_box(x, j * pitch, x + p.wall, (j + 1) * pitch + p.wall);
      }
  for (int j = 0; j + 1 < cy; ++j)
    for (int i = 0; i < cx; ++i)
      if (!open_n[static_cast<std::size_t>(i + cx * j)]) {
        const double y = (j + 1) * pitch;
        wall_box(i * pitch, y, (i + 1) * pitch + p.wall, y + p.wall);
      }
  return g;
}

// A wall across the middle (perpendicular to x) with one door `door` wide, centred in y.
Generated gate(const GenerateParams& p) {
  if (!(p.door > 0.0) || p.door >= p.size.y()) fail("door", "gate: must be in (0, size y)");
  Generated g = mid_start_goal(empty_scene(p, 2), 2, p.keep_out + 1.0);
  const double x0 = 0.5 * (p.size.x() - p.wall), x1 = x0 + p.wall;
  const double y0 = 0.5 * (p.size.y() - p.door), y1 = y0 + p.door;
  g.scene.boxes.push_back({Eigen::Vector3d(x0, 0.0, 0.0), Eigen::Vector3d(x1, y0, 0.0)});
  g.scene.boxes.push_back({Eigen::Vector3d(x0, y1, 0.0), Eigen::Vector3d(x1, p.size.y(), 0.0)});
  return g;
}

// One block between start and goal (Fig. 9): a cube of side `gap` in the middle of the world.
Generated block3d(const GenerateParams& p) {
  Generated g = mid_start_goal(empty_scene(p, 3), 3, p.keep_out + 2.0);
  const Eigen::Vector3d c = 0.5 * p.size, h = Eigen::Vector3d::Constant(0.5 * p.gap);
  g.scene.boxes.push_back({c - h, c + h});
  return g;
}

// Floor-to-ceiling columns scattered like the 2-D forest.
Generated columns3d(const GenerateParams& p) {
  Generated g = mid_start_goal(empty_scene(p, 3), 3, p.keep_out + 0.5);
  Random rng(p.seed);
  for (const auto& c : scatter(rng, p, g, p.count < 0 ? 12 : p.count))
    g.scene.cylinders.push_back({Eigen::Vector3d(c.x(), c.y(), 0.5 * p.size.z()), p.radius, p.size.z()});
  return g;
}

// Horizontal floors `wall` thick, each with a square opening `door` wide at alternating ends; start below, goal above.
Generated floors3d(const GenerateParams& p) {
  const int floors = p.count < 0 ? 2 : p.count;
  if (floors < 1) fail("count", "floors3d: must be >= 1");
  if (!(p.door > 0.0) || p.door >= std::min(p.size.x(), p.size.y())) fail("door", "floors3d: must be smaller than the world");
  Generated g;
  g.scene = empty_scene(p, 3);
  const double storey = p.size.z() / (floors + 1);
  const Eigen::Vector3d mid = 0.5 * p.size;
  g.start = Eigen::Vector3d(mid.x(), mid.y(), 0.5 * storey);
  g.goal = Eigen::Vector3d(mid.x(), mid.y(), p.size.z() - 0.5 * storey);
  for (int f = 1; f <= floors; ++f) {
    const double z0 = f * storey - 0.5 * p.wall, z1 = z0 + p.wall;
    // The opening sits at x in [edge, edge + door], y in [mid - door/2, mid + door/2].
    const double hx0 = (f % 2 == 1) ? 1.0 : p.size.x() - 1.0 - p.door, hx1 = hx0 + p.door;
    const double hy0 = mid.y() - 0.5 * p.door, hy1 = mid.y() + 0.5 * p.door;
    auto slab = [&](double x0, double y0, double x1, double y1) {
      if (x1 > x0 && y1 > y0) g.scene.boxes.push_back({Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1)});
    };
    slab(0.0, 0.0, hx0, p.size.y());
    slab(hx1, 0.0, p.size.x(), p.size.y());
    slab(hx0, 0.0, hx1, hy0);
    slab(hx0, hy1, hx1, p.size.y());
  }
  return g;
}

}  // namespace

std::vector<std::string> generator_kinds() { return {"pillars", "room", "maze", "gate", "block3d", "columns3d", "floors3d"}; }

Generated generate(const GenerateParams& p) {
  for (int a = 0; a < 3; ++a)
    if (!(p.size[a] > 0.0) || !std::isfinite(p.size[a])) fail("size", "must be > 0 along every axis");
  if (!(p.resolution > 0.0)) fail("resolution", "must be > 0");
  if (!(p.radius > 0.0) || !(p.gap > 0.0) || !(p.wall > 0.0) || p.keep_out < 0.0)
    fail("radius", "radius, gap and wall must be > 0 and keep_out >= 0");
  if (p.kind == "pillars") return pillars(p);
  if (p.kind == "room") return room(p);
  if (p.kind == "maze") return maze(p);
  if (p.kind == "gate") return gate(p);
  if (p.kind == "block3d") return block3d(p);
  if (p.kind == "columns3d") return columns3d(p);
  if (p.kind == "floors3d") return floors3d(p);
  std::string list;
  for (const auto& k : generator_kinds()) list += (list.empty() ? "" : ", ") + k;
  fail("kind", "unknown kind '" + p.kind + "' (known: " + list + ")");
}

}  // namespace herd::maps
