// Load time of the warehouse and geb079 maps; collision and clearance queries per second, FCL vs distance field.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <random>
#include <string>

#include "herd/maps/world.h"

namespace {

using herd::maps::World;

const std::string kMaps = std::string(HERD_DATA_DIR) + "/maps/";
const char* kWarehouse = "warehouse.yaml";
const char* kGeb = "geb079.bt";

const World& cached(const std::string& file) {
  static std::map<std::string, std::unique_ptr<World>> worlds;
  auto& w = worlds[file];
  if (!w) {
    w = World::load(kMaps + file);
    w->clearance_exact(0.5 * (w->bounds().min + w->bounds().max));  // builds the FCL structures outside the timing
  }
  return *w;
}

std::vector<Eigen::Vector3d> points(const World& w, std::size_t n) {
  std::mt19937 rng(1);
  std::vector<Eigen::Vector3d> pts(n, Eigen::Vector3d::Zero());
  const auto b = w.bounds();
  for (auto& p : pts)
    for (int a = 0; a < w.dimension(); ++a) p[a] = std::uniform_real_distribution<double>(b.min[a], b.max[a])(rng);
  return pts;
}

void BM_Load(benchmark::State& state, const char* file) {
  for (auto _ : state) benchmark::DoNotOptimize(World::load(kMaps + file));
  state.SetLabel(file);
}

void BM_ClearanceField(benchmark::State& state, const char* file) {
  const World& w = cached(file);
  const auto pts = points(w, 1 << 16);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(w.clearance(pts[i]));
    i = (i + 1) & (pts.size() - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_CollidesField(benchmark::State& state, const char* file) {
  const World& w = cached(file);
  const auto pts = points(w, 1 << 16);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(w.collides(pts[i], 0.3));
    i = (i + 1) & (pts.size() - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_ClearanceFcl(benchmark::State& state, const char* file) {
  const World& w = cached(file);
  const auto pts = points(w, 1 << 10);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(w.clearance_exact(pts[i]));
    i = (i + 1) & (pts.size() - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_CollidesFcl(benchmark::State& state, const char* file) {
  const World& w = cached(file);
  const auto pts = points(w, 1 << 10);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(w.collides_exact(pts[i], 0.3));
    i = (i + 1) & (pts.size() - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK_CAPTURE(BM_Load, warehouse, kWarehouse)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Load, geb079, kGeb)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ClearanceField, warehouse, kWarehouse);
BENCHMARK_CAPTURE(BM_ClearanceField, geb079, kGeb);
BENCHMARK_CAPTURE(BM_CollidesField, warehouse, kWarehouse);
BENCHMARK_CAPTURE(BM_CollidesField, geb079, kGeb);
BENCHMARK_CAPTURE(BM_ClearanceFcl, warehouse, kWarehouse)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ClearanceFcl, geb079, kGeb)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_CollidesFcl, warehouse, kWarehouse)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_CollidesFcl, geb079, kGeb)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
