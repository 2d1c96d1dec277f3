// Load time and peak memory against map size: the same grid as PGM and as PNG; OctoMaps of 10^6, 10^7, 10^8 voxels
// (the campus stand-in). Each case runs in a fresh process; its peak RSS is its VmHWM. Prints a table.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <cstdlib>
#include <string>

#include "herd/maps/image.h"
#include "herd/maps/map_file.h"
#include "herd/maps/octomap_file.h"
#include "herd/maps/octomap_stand_in.h"
#include "herd/maps/pgm.h"
#include "herd/maps/png.h"
#include "herd/maps/world.h"

namespace {

namespace fs = std::filesystem;
using namespace herd::maps;

void write(const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Runs this program again as `--load OP PATH` (a fresh process image, whose VmHWM is the load's own peak RSS): OP is
// read (read_grid), load (World::load), info (the OctoMap walk) or roi (World::load of a region of interest).
void measure(const std::string& what, const std::string& op, const fs::path& path) {
  int fd[2];
  if (pipe(fd) != 0) return;
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fd[1], 1);
    execl("/proc/self/exe", "map_load_bench", "--load", op.c_str(), path.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fd[1]);
  double s = -1.0, kib = -1.0;
  char buf[128] = {};
  if (::read(fd[0], buf, sizeof(buf) - 1) > 0) std::sscanf(buf, "%lf %lf", &s, &kib);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  std::printf("| %s | %.3f s | %.0f MiB |\n", what.c_str(), s, kib / 1024.0);
  std::fflush(stdout);
}

// The child's side of measure(): the operation, its wall time printed [s].
int load(const std::string& op, const std::string& path) {
  const auto t0 = std::chrono::steady_clock::now();
  if (op == "read") {
    (void)read_grid(path);
  } else if (op == "load") {
    (void)World::load(path);
  } else if (op == "info") {
    (void)read_octomap_info(path);
  } else {
    LoadOptions o;
    o.region.interest = Bounds{Eigen::Vector3d(5, 5, 0), Eigen::Vector3d(115, 95, 20)};  // 2.5e7 voxels
    (void)World::load(path, o);
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // VmHWM: the peak resident set of this process image (ru_maxrss would include the forking parent's).
  std::ifstream status("/proc/self/status");
  std::string line;
  double kib = -1.0;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) kib = std::atof(line.c_str() + 6);
  std::printf("%.6f %.0f\n", s, kib);
  return 0;
}

// The warehouse tiled k x k times, as PGM and as 8-bit grey and RGB PNG.
void write_images(const fs::path& dir, const std::string& data, int k) {
  const PgmImage w = decode_pgm(read(data + "/maps/warehouse.pgm"), "warehouse.pgm");
  PgmImage big;
  big.width = w.width * k;
  big.height = w.height * k;
  big.px.resize(static_cast<std::size_t>(big.width) * big.height);
  for (int r = 0; r < big.height; ++r)
    for (int c = 0; c < big.width; ++c)
      big.px[static_cast<std::size_t>(r) * big.width + c] = w.px[static_cast<std::size_t>(r % w.height) * w.width + c % w.width];
  RasterImage grey = raster_from_pgm(big), rgb = grey;
  rgb.channels = 3;
  rgb.px.clear();
  for (std::uint16_t v : big.px) rgb.px.insert(rgb.px.end(), {v, v, v});
  write(dir / "m.pgm", encode_pgm(big));
  write(dir / "g.png", encode_png(grey));
  write(dir / "c.png", encode_png(rgb));
}

void image_cases(const fs::path& dir, const std::string& data, int k) {
  write_images(dir, data, k);
  const std::string tag = std::to_string(1006 * k) + " x " + std::to_string(1674 * k);
  for (const char* img : {"m.pgm", "g.png", "c.png"}) {
    const fs::path yaml = dir / (std::string(img) + ".yaml");
    write(yaml, "image: " + std::string(img) + "\nresolution: 0.03\norigin: [0, 0, 0]\nnegate: 0\n"
                "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
    const std::string kind = img[0] == 'm' ? "PGM" : img[0] == 'g' ? "PNG grey" : "PNG RGB";
    const auto size = fs::file_size(dir / img);
    const std::string name = "warehouse x" + std::to_string(k * k) + " " + tag + ", " + kind;
    measure(name + " (" + std::to_string(size / 1024) + " kB): read_grid", "read", yaml);
    measure(name + ": World::load", "load", yaml);
  }
}

void octomap_case(const fs::path& dir, const Eigen::Vector3d& size, int buildings) {
  CampusParams p;
  p.size = size;
  p.buildings = buildings;
  const fs::path bt = dir / "campus.bt";
  write(bt, campus_octomap_bt(p));
  const double voxels = (size / p.resolution).prod();
  char tag[160];
  std::snprintf(tag, sizeof(tag), "campus3d %.0e voxels (%.0f x %.0f x %.0f m, %ju kB)", voxels, size.x(), size.y(),
                size.z(), static_cast<std::uintmax_t>(fs::file_size(bt) / 1024));
  measure(std::string(tag) + ": map info (walk)", "info", bt);
  if (voxels <= static_cast<double>(kMaxVoxels)) {
    measure(std::string(tag) + ": World::load (whole)", "load", bt);
  } else {
    measure(std::string(tag) + ": World::load (110 x 90 x 20 m region of interest)", "roi", bt);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "--load") return load(argv[2], argv[3]);
  const fs::path dir = fs::temp_directory_path() / ("herd_map_load_bench_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::printf("| case | wall time | peak RSS |\n|---|---|---|\n");
  image_cases(dir, HERD_DATA_DIR, 1);
  image_cases(dir, HERD_DATA_DIR, 4);
  octomap_case(dir, Eigen::Vector3d(20, 25, 20), 2);     // 1.25e6 voxels
  octomap_case(dir, Eigen::Vector3d(80, 62.5, 20), 10);  // 1.25e7 voxels
  octomap_case(dir, Eigen::Vector3d(320, 250, 20), 60);  // 2e8 voxels (the heavy test's campus)
  fs::remove_all(dir);
}
