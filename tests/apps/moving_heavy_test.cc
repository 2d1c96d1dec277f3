// 100 randomised crossings per scenario (label heavy): each obstacle's start time and speed drawn per trial
// (moving_random), each trial run with the hold layer on and off. Reports contact and success rates; asserts that
// noise-free runs whose plan succeeded and whose layer was on have no contact.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "herd/mission/batch.h"
#include "herd/mission/io.h"
#include "tests/apps/moving_cases.h"

namespace herd::test {
namespace {
using nlohmann::json;

// Runs 100 trials of `name` with moving_random {time_shift [s], speed_spread} and the layer on and off.
void report_crossings(const std::string& name, double time_shift, double speed_spread) {
  const std::string file = std::string(HERD_DATA_DIR) + "/scenarios/" + name + ".json";
  const std::vector<json> lines = randomised_crossings(file, time_shift, speed_spread, 100,
                                                      {mission::parse_sweep("moving_avoidance.policy=avoid,ignore")});
  ASSERT_EQ(lines.size(), 200u);
  int contact[2] = {0, 0}, success[2] = {0, 0}, planned[2] = {0, 0};
  for (const json& line : lines) {
    const int on = line["parameters"]["moving_avoidance.policy"] == "avoid" ? 1 : 0;
    if (line["status"] == "plan_failed") continue;
    ++planned[on];
    const std::string reason = line.value("reason", "");
    const bool hit = reason.find("touched moving obstacle") != std::string::npos;
    contact[on] += hit;
    success[on] += line["status"] == "reached_goal";
    if (on) {
      EXPECT_FALSE(hit) << "trial " << line["trial"] << " (seed " << line["seed"] << "): " << reason;
    }
  }
  for (int on : {1, 0})
    std::printf("%s, layer %s: %d planned runs, contact rate %.2f, success rate %.2f\n", name.c_str(),
                on ? "on " : "off", planned[on], planned[on] ? double(contact[on]) / planned[on] : 0.0,
                planned[on] ? double(success[on]) / planned[on] : 0.0);
  EXPECT_EQ(planned[1], 100);
  EXPECT_GT(contact[0], 0);  // the crossings are a real threat with the layer off
}

TEST(MovingHeavy, RandomisedDepotCrossingsHaveNoContactWithTheLayerOn) {
  report_crossings("depot-vehicle-crossing", 30.0, 0.5);
}

TEST(MovingHeavy, RandomisedAircraftPassesHaveNoContactWithTheLayerOn) {  // 3-D
  report_crossings("drone-school-aircraft", 10.0, 0.5);
}

}  // namespace
}  // namespace herd::test
