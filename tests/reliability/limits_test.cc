// Caps on hostile input (docs/reliability.md): every reader accepts an input at its cap and refuses one just above
// it with an error naming the file, key and limit, before allocating for it.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cstdint>
#include <string>

#include "herd/core/error.h"
#include "maps/file_bytes.h"
#include "herd/maps/octomap_file.h"
#include "herd/maps/pgm.h"
#include "herd/mission/io.h"
#include "herd/mission/scenario.h"
#include "tests/reliability/support.h"

namespace herd::reliability_test {
namespace {

using nlohmann::json;

json small_scenario() {
  return json::parse(R"({"dimension": 2, "goal": {"position": [30, 0]}, "herd": {"positions": [[0, 0]]},
                         "herders": {"count": 5}, "simulation": {"duration": 10}})");
}

// The error parse_scenario throws for j ("" when it accepts it).
std::string scenario_error(const json& j) {
  try {
    (void)mission::parse_scenario(j, "limits.json");
    return "";
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), "limits.json");
    return e.key() + ": " + e.rule();
  }
}

// Herders far from any herd the tests build (random placement cannot find room next to 100,000 sheep).
json far_herders() {
  return {{"count", 5}, {"positions", {{2000, 0}, {2001, 0}, {2002, 0}, {2003, 0}, {2004, 0}}}};
}

json positions(long long n) {
  json a = json::array();
  for (long long i = 0; i < n; ++i) a.push_back({0.5 * static_cast<double>(i % 1000), 0.5 * static_cast<double>(i / 1000)});
  return a;
}

TEST(Limits, HerdCountAtTheCapIsAcceptedAndOneMoreIsRefused) {
  json j = small_scenario();
  j["herd"] = {{"count", mission::kMaxHerdSize}, {"center", {0, 0}}, {"spread", 200}};
  j["herders"] = far_herders();
  j["simulation"]["record_trajectory"] = false;
  EXPECT_EQ(scenario_error(j), "");
  j["herd"]["count"] = mission::kMaxHerdSize + 1;
  const std::string cap = std::to_string(mission::kMaxHerdSize), above = std::to_string(mission::kMaxHerdSize + 1);
  EXPECT_EQ(scenario_error(j), "herd.count: must be in [1, " + cap + "], got " + above);
}

TEST(Limits, HerdPositionsAtTheCapAreAcceptedAndOneMoreIsRefused) {
  json j = small_scenario();
  j["simulation"]["record_trajectory"] = false;
  j["herders"] = far_herders();
  j["herd"]["positions"] = positions(mission::kMaxHerdSize);
  EXPECT_EQ(scenario_error(j), "");
  j["herd"]["positions"] = positions(mission::kMaxHerdSize + 1);
  EXPECT_EQ(scenario_error(j), "herd.positions: must hold at most " + std::to_string(mission::kMaxHerdSize) +
                                   " positions, got " + std::to_string(mission::kMaxHerdSize + 1));
}

TEST(Limits, HerderCountAtTheCapIsAcceptedAndOneMoreIsRefused) {
  json j = small_scenario();
  j["herders"] = {{"count", mission::kMaxHerders}, {"placement", "random"}, {"spread", 50}};
  EXPECT_EQ(scenario_error(j), "");
  j["herders"]["count"] = mission::kMaxHerders + 1;
  EXPECT_EQ(scenario_error(j), "herders.count: must be in [1, 1000], got 1001");
}

TEST(Limits, WaypointsAtTheCapAreAcceptedAndOneMoreIsRefused) {
  json j = small_scenario();
  j["waypoints"] = positions(mission::kMaxWaypoints);
  EXPECT_EQ(scenario_error(j), "");
  j["waypoints"] = positions(mission::kMaxWaypoints + 1);
  EXPECT_EQ(scenario_error(j), "waypoints: must hold at most 100000 positions, got 100001");
}

TEST(Limits, TrajectoryAtTheCapIsAcceptedAndOneSampleMoreIsRefused) {
  // (sheep + herders + 2) x dimension = (93 + 5 + 2) x 2 = 200 numbers a sample: 2.5e4 samples reach the cap.
  json j = small_scenario();
  j["herd"]["positions"] = positions(93);
  j["simulation"] = {{"duration", 24999.0}, {"sample_interval", 1.0}, {"dt", 0.01}};
  const double per_sample = 200.0;
  ASSERT_EQ((24999.0 + 1.0) * per_sample, mission::kMaxTrajectoryValues);
  EXPECT_EQ(scenario_error(j), "");
  j["simulation"]["duration"] = 25000.0;
  const std::string e = scenario_error(j);
  EXPECT_NE(e.find("simulation.sample_interval: the trajectory would hold 5000200 numbers"), std::string::npos) << e;
  j["simulation"]["record_trajectory"] = false;  // not recorded: no cap
  EXPECT_EQ(scenario_error(j), "");
}

// A sparse file of `bytes` bytes (zeros): no disk used, read at memory speed.
std::string sparse_file(const TempDir& dir, const std::string& name, long long bytes) {
  const std::string path = dir.file(name);
  write_file(path, "");
  EXPECT_EQ(::truncate(path.c_str(), bytes), 0);
  return path;
}

TEST(Limits, JsonInputAtTheCapIsReadAndOneByteMoreIsRefused) {
  TempDir dir("limits_json");
  const long long cap = static_cast<long long>(mission::kMaxInputBytes);
  EXPECT_EQ(mission::read_text_file(sparse_file(dir, "at.json", cap), "a scenario").size(), mission::kMaxInputBytes);
  const std::string above = sparse_file(dir, "above.json", cap + 1);
  try {
    (void)mission::read_text_file(above, "a scenario");
    FAIL() << "a file above the cap was read";
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), above);
    EXPECT_EQ(e.rule(), "file exceeds the limit of 268435456 bytes");
  }
}

TEST(Limits, MapFileAtTheCapIsReadAndOneByteMoreIsRefusedUnread) {
  TempDir dir("limits_map");
  EXPECT_EQ(maps::read_file_bytes(sparse_file(dir, "at.pgm", maps::kMaxFileBytes)).size(),
            static_cast<std::size_t>(maps::kMaxFileBytes));
  const std::string above = sparse_file(dir, "above.pgm", maps::kMaxFileBytes + 1);
  try {
    (void)maps::read_file_bytes(above);
    FAIL() << "a map file above the cap was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("exceeds the limit of 1073741824 bytes"), std::string::npos) << e.what();
  }
}

// The error decode_pgm gives for a header of w x h pixels with no raster after it.
std::string pgm_error(long long w, long long h) {
  try {
    (void)maps::decode_pgm("P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n", "cap.pgm");
    return "";
  } catch (const Error& e) {
    return e.what();
  }
}

TEST(Limits, PgmAtThePixelCapGetsToTheRasterAndOneRowMoreIsRefusedFirst) {
  // 16384 x 16384 = 2^28 pixels: the header passes, the (missing) raster is what is refused.
  EXPECT_EQ(16384LL * 16384LL, maps::kMaxPgmPixels);
  const std::string at = pgm_error(16384, 16384);
  EXPECT_NE(at.find("truncated"), std::string::npos) << at;
  EXPECT_EQ(at.find("limit"), std::string::npos) << at;
  const std::string above = pgm_error(16384, 16385);
  EXPECT_NE(above.find("exceeds the limit of 268435456 pixels"), std::string::npos) << above;
  // Sizes whose product overflows 64 bits (a fuzzer's find, tests/fuzz/corpus/pgm/overflowing_size.pgm).
  const std::string huge = pgm_error(110010000, 100100000005LL);
  EXPECT_NE(huge.find("exceeds the limit"), std::string::npos) << huge;
}

// OctoMap .bt bytes: a chain of inner nodes (child 0) from the root down to `depth`, where the node holds
// `occupied_children` occupied leaves (children 0, 1, ...) of span 2^(15 - depth) voxels.
std::string bt_chain(int depth, int occupied_children, bool extra_voxel_under_child_2) {
  std::string data;
  long long nodes = 0;
  auto node = [&](std::uint16_t bits) {
    data.push_back(static_cast<char>(bits & 0xff));
    data.push_back(static_cast<char>(bits >> 8));
    ++nodes;
  };
  for (int d = 0; d < depth; ++d) node(3);  // child 0 inner
  std::uint16_t bits = 0;
  for (int i = 0; i < occupied_children; ++i) bits |= static_cast<std::uint16_t>(2u << (2 * i));
  if (extra_voxel_under_child_2) bits |= static_cast<std::uint16_t>(3u << 4);
  node(bits);
  nodes += occupied_children;
  if (extra_voxel_under_child_2) {
    for (int d = depth + 1; d < 15; ++d) node(3);
    node(2);  // one voxel (span 1) at the corner of child 2
    ++nodes;
  }
  return "# Octomap OcTree binary file\nid OcTree\nsize " + std::to_string(nodes) + "\nres 0.1\ndata\n" + data;
}

TEST(Limits, OctomapAtTheVoxelCapIsDecodedAndOneVoxelRowBeyondIsRefused) {
  // Two occupied 256^3 leaves side by side: 512 x 256 x 256 = 2^25 voxels, exactly the cap.
  const maps::Grid at = maps::decode_octomap(bt_chain(7, 2, false), "at.bt");
  EXPECT_EQ(static_cast<long long>(at.nx) * at.ny * at.nz, maps::kMaxVoxels);
  // One voxel more in y (under the third child) widens the box to 512 x 257 x 256.
  try {
    (void)maps::decode_octomap(bt_chain(7, 2, true), "above.bt");
    FAIL() << "a tree above the voxel cap was decoded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tree spans 512 x 257 x 256 voxels, more than the limit of 33554432"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace herd::reliability_test
