// map_server YAML keys herd does not read: ignored with one warning line, unless they look like a misspelt known key.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "herd/maps/ros_map.h"
#include "herd/maps/world.h"

namespace herd::maps {
namespace {

const std::string kBase = "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.2\n";

// The warnings parse_ros_map_yaml sends for the given YAML text.
std::vector<std::string> warnings_of(const std::string& text) {
  std::vector<std::string> got;
  const WarningSink old = set_warning_sink([&got](const std::string& line) { got.push_back(line); });
  try {
    parse_ros_map_yaml(text, "m.yaml");
  } catch (...) {
    set_warning_sink(old);
    throw;
  }
  set_warning_sink(old);
  return got;
}

TEST(YamlKeys, KeysMapServerIgnoresGiveOneWarningEach) {
  for (const char* key : {"map_name", "origin_yaw", "cost_translation_table", "frame_id", "image_format"}) {
    const std::vector<std::string> w = warnings_of(kBase + key + ": 1\n");
    ASSERT_EQ(w.size(), 1u) << key;
    EXPECT_EQ(w[0], "m.yaml: key '" + std::string(key) + "': ignored (map_server does not read it)");
  }
  EXPECT_TRUE(warnings_of(kBase + "mode: scale\nnegate: 1\n").empty());
}

TEST(YamlKeys, NearMissesOfKnownKeysStayErrors) {
  const std::pair<const char*, const char*> typos[] = {
      {"resolutoin", "resolution"}, {"Resolution", "resolution"},    {"free-thresh", "free_thresh"},
      {"free_threshold", "free_thresh"}, {"occupied_tresh", "occupied_thresh"}, {"imag", "image"},
      {"nagate", "negate"},         {"res", "resolution"},           {"mod", "mode"}};
  for (const auto& [typo, meant] : typos) {
    try {
      warnings_of(kBase + typo + ": 1\n");
      ADD_FAILURE() << typo << " accepted";
    } catch (const MapError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("key '" + std::string(typo) + "': unknown: a misspelling of '" + meant + "'?"),
                std::string::npos)
          << what;
      EXPECT_NE(what.find("m.yaml"), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace herd::maps
