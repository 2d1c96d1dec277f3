// A campus-size OctoMap (2 x 10^8 voxels in its box, label heavy): `herd map info` walks it without a grid, and a
// planned `herd run` crops it to the mission's region of interest; peak memory of each is measured and bounded.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

#include "tests/maps/peak_rss.h"
#include "tests/maps/test_support.h"

namespace herd::maps {
namespace {

const std::string kCampus = std::string(HERD_DATA_DIR) + "/maps/campus3d.bt";
const std::string kScenario = std::string(HERD_DATA_DIR) + "/scenarios/campus3d.json";

TEST(LargeOctomap, InfoWalksTwoHundredMillionVoxelsWithoutAGrid) {
  const auto dir = test::temp_dir("large_info");
  const test::Measured m = test::run_measured({HERD_BINARY, "map", "info", kCampus}, (dir / "out").string(),
                                        (dir / "err").string());
  std::printf("herd map info campus3d.bt: exit %d, peak RSS %.1f MiB\n", m.code, m.peak_mib);
  ASSERT_EQ(m.code, 0) << test::read_file(dir / "err");
  const auto j = nlohmann::json::parse(test::read_file(dir / "out"));
  EXPECT_EQ(j["voxels"].get<long long>(), 200000000LL);
  EXPECT_FALSE(j["fits_dense"].get<bool>());
  EXPECT_EQ(j["occupied"].get<long long>() + j["free"].get<long long>() + j["unknown"].get<long long>(), 200000000LL);
  EXPECT_LT(m.peak_mib, 256.0) << "info must not make the 200 MB dense grid";
}

TEST(LargeOctomap, TheWholeBoxIsRefusedDenseAndOneLineSaysHowToCrop) {
  const auto dir = test::temp_dir("large_whole");
  const test::Measured m = test::run_measured({HERD_BINARY, "map", "convert", kCampus, (dir / "all.bt").string()},
                                              (dir / "out").string(), (dir / "err").string());
  EXPECT_EQ(m.code, 2);
  const std::string err = test::read_file(dir / "err");
  EXPECT_EQ(err.find('\n'), err.size() - 1) << err;
  EXPECT_NE(err.find("spans 1600 x 1250 x 100 voxels, more than the limit"), std::string::npos) << err;
  EXPECT_NE(err.find("map.bounds"), std::string::npos) << err;
}

TEST(LargeOctomap, ShippedStandInIsWhatTheGeneratorWrites) {
  const auto dir = test::temp_dir("large_gen");
  const std::string out = (dir / "campus.bt").string();
  const test::Measured m = test::run_measured({HERD_BINARY, "map", "generate", "campus3d", "-o", out, "--size", "320,250,20",
                                         "--resolution", "0.2", "--seed", "1", "--count", "60"},
                                        (dir / "out").string(), (dir / "err").string());
  ASSERT_EQ(m.code, 0) << test::read_file(dir / "err");
  EXPECT_TRUE(test::read_file(out) == test::read_file(kCampus));
}

TEST(LargeOctomap, PlannedRunOnTheCampusCropsToTheRegionOfInterest) {
  const auto dir = test::temp_dir("large_run");
  const std::string result = (dir / "result.json").string();
  const test::Measured m = test::run_measured({HERD_BINARY, "run", kScenario, "-o", result}, (dir / "out").string(),
                                        (dir / "err").string());
  std::printf("herd run campus3d.json: exit %d, peak RSS %.1f MiB\n", m.code, m.peak_mib);
  ASSERT_EQ(m.code, 0) << test::read_file(dir / "err");
  const auto j = nlohmann::json::parse(test::read_file(result));
  EXPECT_EQ(j["plan"]["status"], "exact") << j["plan"].dump().substr(0, 2000);
  EXPECT_FALSE(j.contains("failure")) << j["failure"].dump();
  EXPECT_LT(m.peak_mib, 1024.0) << "campus-size maps stay well under the 4 GiB asked for (measured: 320 MiB)";
}

}  // namespace
}  // namespace herd::maps
