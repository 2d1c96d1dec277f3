// Herder vehicles end to end (docs/vehicles.md): the m3pi experiment in its walled arena over its five seeded trials,
// and a unicycle team herding along a planned route through the Fig. 6b room; the limits and the absence of contacts
// are checked on the result's sampled trajectory (trajectory.herder_heading, herder_speed, herders).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "herd/mission/result.h"
#include "tests/apps/cli_support.h"

namespace herd::test {
namespace {
using nlohmann::json;
const std::string kScenarios = std::string(HERD_DATA_DIR) + "/scenarios/";
constexpr double kPi = 3.14159265358979323846;

// Every sampled step respects the vehicle's limits: |v| <= max_speed, |d psi| <= max_turn_rate dt,
// |d position| <= max_speed dt, |d v| <= max_acceleration dt; and herder bodies never overlap.
void expect_within_limits(const json& herders, const json& tr) {
  const double vmax = herders["max_speed"], wmax = herders["max_turn_rate"], amax = herders["max_acceleration"];
  const double body = herders["body_radius"];
  const json &t = tr["t"], &pos = tr["herders"], &psi = tr["herder_heading"], &v = tr["herder_speed"];
  ASSERT_GT(t.size(), 10u);
  ASSERT_EQ(psi.size(), t.size());
  ASSERT_EQ(v.size(), t.size());
  const double slack = 2e-6;  // the result rounds to 1e-6
  for (std::size_t k = 0; k < t.size(); ++k) {
    const std::size_t m = pos[k].size();
    for (std::size_t j = 0; j < m; ++j) {
      ASSERT_LE(std::abs(v[k][j].get<double>()), vmax + slack);
      for (std::size_t i = j + 1; i < m; ++i) {
        const double dx = pos[k][j][0].get<double>() - pos[k][i][0].get<double>();
        const double dy = pos[k][j][1].get<double>() - pos[k][i][1].get<double>();
        ASSERT_GT(std::hypot(dx, dy), 2.0 * body) << "herders " << j << ", " << i << " overlap at sample " << k;
      }
      if (k == 0) continue;
      const double span = t[k].get<double>() - t[k - 1].get<double>();
      const double turn = std::remainder(psi[k][j].get<double>() - psi[k - 1][j].get<double>(), 2.0 * kPi);
      ASSERT_LE(std::abs(turn), wmax * span + slack) << "herder " << j << " sample " << k;
      const double dx = pos[k][j][0].get<double>() - pos[k - 1][j][0].get<double>();
      const double dy = pos[k][j][1].get<double>() - pos[k - 1][j][1].get<double>();
      ASSERT_LE(std::hypot(dx, dy), vmax * span + slack);
      ASSERT_LE(std::abs(v[k][j].get<double>() - v[k - 1][j].get<double>()), amax * span + slack);
    }
  }
}

json run(const std::string& scenario, const std::string& tag) {
  const std::string out = temp_dir("vehicles") + "/" + tag + ".json";
  const CliResult r = run_herd("run --no-timing '" + scenario + "' -o '" + out + "'", tag);
  EXPECT_EQ(r.code, 0) << r.err;
  return json::parse(slurp(out));
}

TEST(Vehicles, M3piExperimentReachesTheGoalWithoutContactAndWithinItsLimits) {
  const json res = run(kScenarios + "m3pi-experiment.json", "m3pi");
  const json& sim = res["simulation"];
  ASSERT_EQ(sim["status"], "reached_goal") << sim.dump().substr(0, 300);
  EXPECT_EQ(sim["collisions"]["herders"], 0);
  EXPECT_EQ(sim["collisions"]["herder_herder"], 0);
  EXPECT_EQ(sim["collisions"]["herder_sheep"], 0);
  EXPECT_GT(sim["min_clearance"]["herders"].get<double>(), 0.0);
  EXPECT_TRUE(sim["safety_interventions"].is_number_integer());  // the certified route leaves ORCA nothing to do
  expect_within_limits(res["scenario"]["herders"], sim["trajectory"]);
}

TEST(Vehicles, M3piExperimentReachesTheGoalInItsFiveSeededTrials) {
  const std::string out = temp_dir("vehicles") + "/m3pi-trials.jsonl";
  std::remove(out.c_str());
  const CliResult r = run_herd("batch '" + kScenarios + "m3pi-experiment.json' --trials 5 --jobs 2 -q -o '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = slurp(out);
  std::size_t lines = 0, start = 0;
  for (std::size_t end; (end = text.find('\n', start)) != std::string::npos; start = end + 1) {
    const json line = json::parse(text.substr(start, end - start));
    if (lines++ == 0) continue;  // the header
    EXPECT_EQ(line["status"], "reached_goal") << "trial " << line["trial"];
    EXPECT_EQ(line["collisions"]["herders"], 0);
    EXPECT_EQ(line["collisions"]["herder_herder"], 0);
    EXPECT_TRUE(line["safety_interventions"].is_number_integer());
    EXPECT_LT(line["time_to_goal"].get<double>(), 60.0);
  }
  EXPECT_EQ(lines, 6u);
}

TEST(Vehicles, UnicycleTeamHerdsAlongAPlannedRouteThroughTheRoom) {
  // Fig. 6b (four sheep, six herders, boxes between start and goal) with unicycle herders and every realism option.
  json sc = json::parse(slurp(kScenarios + "fig6b.json"));
  sc["map"]["file"] = std::string(HERD_DATA_DIR) + "/maps/room.yaml";
  sc["herders"].update(json{{"vehicle", "unicycle"},      {"max_speed", 2.0},        {"max_turn_rate", 6.0},
                            {"max_acceleration", 4.0},    {"unicycle_offset", 0.1},  {"tracking_gain", 10.0},
                            {"control_period", 0.05},     {"measurement_delay", 0.1}, {"actuation_noise", 0.05},
                            {"avoidance", {{"enabled", true}}}});
  const std::string file = write_file("unicycle-room.json", sc.dump());
  const json res = run(file, "unicycle-room");
  const json& sim = res["simulation"];
  ASSERT_EQ(sim["status"], "reached_goal") << sim.dump().substr(0, 300);
  EXPECT_EQ(res["plan"]["status"], "exact");
  EXPECT_GE(sim["route"].size(), 3u);  // a route with turns, not the straight line
  EXPECT_EQ(sim["collisions"]["herders"], 0);
  EXPECT_EQ(sim["collisions"]["herd"], 0);
  EXPECT_EQ(sim["collisions"]["herder_herder"], 0);
  EXPECT_GT(sim["min_clearance"]["herders"].get<double>(), 0.0);
  expect_within_limits(res["scenario"]["herders"], sim["trajectory"]);
}

TEST(Vehicles, ResultWithVehicleKeysReadsBackAndWritesAgainTheSame) {
  const json res = run(kScenarios + "m3pi-experiment.json", "m3pi-roundtrip");
  ASSERT_TRUE(res["simulation"]["trajectory"].contains("herder_heading"));
  const mission::Result back = mission::result_from_json(res, "m3pi.json");
  EXPECT_EQ(back.scenario.model.herders.vehicle, control::VehicleKind::kUnicycle);
  EXPECT_TRUE(back.scenario.model.herders.avoidance.enabled);
  EXPECT_EQ(mission::to_json(back).dump(), res.dump());
}

TEST(Vehicles, BadVehicleKeysAreExitTwoNamingTheKey) {
  for (const auto& [key, value] : std::vector<std::pair<std::string, json>>{{"vehicle", "tank"},
                                                                           {"max_turn_rate", -1.0},
                                                                           {"control_period", 1.0},
                                                                           {"unicycle_offset", 0.0},
                                                                           {"actuation_noise", "loud"}}) {
    json sc = json::parse(slurp(kScenarios + "fig5.json"));
    sc["herders"][key] = value;
    const std::string file = write_file("bad-" + key + ".json", sc.dump());
    const CliResult r = run_herd("run --no-timing '" + file + "'", "bad");
    EXPECT_EQ(r.code, 2) << key;
    EXPECT_NE(r.err.find("herders." + key), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace herd::test
