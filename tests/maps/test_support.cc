#include "tests/maps/test_support.h"

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace herd::maps::test {

Grid ascii_grid(const std::vector<std::string>& rows, double resolution, const Eigen::Vector3d& origin) {
  const int ny = static_cast<int>(rows.size());
  const int nx = static_cast<int>(rows.front().size());
  Grid g = Grid::filled(2, nx, ny, 1, resolution, origin, Cell::kFree);
  for (int r = 0; r < ny; ++r)
    for (int i = 0; i < nx; ++i) {
      const char c = rows[static_cast<std::size_t>(r)][static_cast<std::size_t>(i)];
      g.cells[g.index(i, ny - 1 - r)] = c == '#' ? Cell::kOccupied : c == '?' ? Cell::kUnknown : Cell::kFree;
    }
  return g;
}

double brute_force_clearance(const Grid& g, const Eigen::Vector3d& p, bool unknown_blocks) {
  const int d = g.dimension;
  const Bounds b = g.bounds();
  const Eigen::Vector3i c = g.cell_of(p);
  auto blocks = [&](Cell s) { return s == Cell::kOccupied || (s == Cell::kUnknown && unknown_blocks); };
  const bool inside_p = g.inside(c.x(), c.y(), c.z());
  const bool blocked = !inside_p || blocks(g.at(c.x(), c.y(), c.z()));
  double best2 = std::numeric_limits<double>::infinity();
  if (!blocked) {
    for (int a = 0; a < d; ++a) {
      const double m = std::min(p[a] - b.min[a], b.max[a] - p[a]);
      best2 = std::min(best2, m * m);
    }
  }
  const double h = 0.5 * g.resolution;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        if (blocks(g.at(i, j, k)) != !blocked) continue;  // look for the other kind of cell
        const Eigen::Vector3d q = g.center(i, j, k);
        double s = 0.0;
        for (int a = 0; a < d; ++a) {
          const double e = std::max(0.0, std::abs(p[a] - q[a]) - h);
          s += e * e;
        }
        best2 = std::min(best2, s);
      }
  return blocked ? -std::sqrt(best2) : std::sqrt(best2);
}

namespace {
// Folders made by temp_dir, removed when the test program ends.
struct TempDirs {
  std::vector<std::filesystem::path> made;
  ~TempDirs() {
    std::error_code ec;
    for (const auto& d : made) std::filesystem::remove_all(d, ec);
  }
};
}  // namespace

std::filesystem::path temp_dir(const std::string& tag) {
  static TempDirs dirs;
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("herd_maps_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  dirs.made.push_back(dir);
  return dir;
}

void write_file(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace herd::maps::test
