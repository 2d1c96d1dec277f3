// The scenario schema (mission/scenario.cc): docs/scenario.md's key table says what the schema declares, every
// declared key is validated under its own name, and the echo leaves out only what its one rule says.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "herd/core/error.h"
#include "herd/mission/scenario.h"

namespace herd::mission {
namespace {
using nlohmann::json;

json minimal() {
  return json::parse(R"({"dimension": 2, "goal": {"position": [0, 0]}, "herd": {"positions": [[5, 5]]},
                         "herders": {"count": 4}})");
}

struct Row {
  std::string type, def, meaning;
};

// The key table of docs/scenario.md: `key` -> its cells.
std::map<std::string, Row> key_table() {
  std::ifstream in(std::string(HERD_DATA_DIR) + "/../docs/scenario.md");
  EXPECT_TRUE(in) << "docs/scenario.md not found";
  std::map<std::string, Row> rows;
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line == "| key | type | default | meaning |") inside = true;
    if (!inside) continue;
    if (line.empty() || line[0] != '|') break;
    std::vector<std::string> cells;
    std::stringstream ss(line.substr(2, line.size() - 4));
    for (std::string c; std::getline(ss, c, '|');) cells.push_back(c);
    if (cells.size() < 4 || cells[0].size() < 3 || cells[0][0] != '`') continue;
    auto trim = [](const std::string& s) {
      const auto a = s.find_first_not_of(' ');
      return a == std::string::npos ? std::string() : s.substr(a, s.find_last_not_of(' ') - a + 1);
    };
    std::string meaning;  // '|' escaped as \| inside a cell splits it: glue the rest back
    for (std::size_t i = 3; i < cells.size(); ++i) meaning += (i > 3 ? "|" : "") + cells[i];
    rows[trim(cells[0]).substr(1, trim(cells[0]).size() - 2)] = {trim(cells[1]), trim(cells[2]), trim(meaning)};
  }
  return rows;
}

// The default as the table writes it.
std::string written_default(const KeyInfo& k) {
  if (k.required) return "required";
  if (!k.shown.empty()) return k.shown;
  if (k.type == "string") return "`\"" + k.default_value.get<std::string>() + "\"`";
  return k.default_value.dump();
}

TEST(ScenarioSchema, DocsKeyTableMatchesTheSchema) {
  const std::map<std::string, Row> rows = key_table();
  ASSERT_GT(rows.size(), 50u);
  std::set<std::string> sections;
  for (const KeyInfo& k : scenario_keys()) {
    SCOPED_TRACE(k.key);
    sections.insert(k.key.substr(0, k.key.find('.')));
    const auto it = rows.find(k.key);
    ASSERT_NE(it, rows.end()) << "no row for the key in docs/scenario.md";
    const Row& r = it->second;
    EXPECT_EQ(r.type, k.type);
    const std::string want = written_default(k);
    if ((k.type == "number" || k.type == "integer") && k.shown.empty() && !k.required) {
      EXPECT_EQ(std::stod(r.def), k.default_value.get<double>()) << "table default " << r.def;
    } else {
      EXPECT_EQ(r.def, want);
    }
    if (!k.unit.empty()) {
      EXPECT_NE(r.meaning.find("[" + k.unit + "]"), std::string::npos) << r.meaning;
    }
    if (r.meaning.back() == ']') {  // a trailing [unit] is the key's unit
      const std::string unit = r.meaning.substr(r.meaning.rfind('[') + 1);
      EXPECT_EQ(unit.substr(0, unit.size() - 1), k.unit) << r.meaning;
    }
    for (const std::string& c : k.choices) EXPECT_NE(r.meaning.find("`" + c + "`"), std::string::npos) << c;
  }
  // Every row of the table is a key of the schema (nothing is read by hand beside it).
  std::set<std::string> schema_keys;
  for (const KeyInfo& k : scenario_keys()) schema_keys.insert(k.key);
  for (const auto& kv : rows) {
    const std::string& key = kv.first;
    if (key.find('`') == std::string::npos) {
      EXPECT_TRUE(schema_keys.count(key)) << key << ": in the table but not in the schema";
    }
  }
}

// Every key of the schema refuses a value of the wrong type, and the error names that key.
TEST(ScenarioSchema, EveryKeyRefusesAWrongTypeUnderItsOwnName) {
  int checked = 0;
  for (const KeyInfo& k : scenario_keys()) {
    json j = minimal();
    const json bad = k.type == "string" ? json(k.choices.empty() ? json(3) : json("no-such-value")) : json("x");
    std::string want = k.key;
    const auto item = k.key.find("[].");
    if (item == std::string::npos) {
      set_dotted(&j, k.key, bad);
    } else {  // a list item's key: one valid item, that key made bad
      json one = json::parse(R"({"radius": 1, "path": [[0, 1, 1]]})");
      set_dotted(&one, k.key.substr(item + 3), bad);
      j[k.key.substr(0, item)] = json::array({one});
      want = k.key.substr(0, item) + "[0]." + k.key.substr(item + 3);
    }
    try {
      parse_scenario(j, "mem.json");
      ADD_FAILURE() << k.key << " accepted " << bad.dump();
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), want);
      EXPECT_EQ(e.file(), "mem.json");
      ++checked;
    }
  }
  EXPECT_GT(checked, 90);
}

// The echo's one rule: a key added after herd.result/1 is left out at its default and written when changed; the
// echo reads back to itself.
TEST(ScenarioSchema, EchoLeavesOutChangedKeysOnlyAtTheirDefault) {
  json j = minimal();
  const json plain = to_json(parse_scenario(j, "mem.json"));
  EXPECT_FALSE(plain["simulation"].contains("threads"));
  EXPECT_FALSE(plain["herd"]["flocking"].contains("tolerance"));
  EXPECT_FALSE(plain["herd"].contains("walls"));
  EXPECT_FALSE(plain["herders"].contains("unicycle_offset"));
  EXPECT_FALSE(plain["simulation"].contains("goal_tolerance"));  // echoed as goal.tolerance
  EXPECT_TRUE(plain["planner"].contains("corridor_tolerance"));   // a herd.result/1 key: always written
  j["simulation"] = {{"threads", 2}, {"goal_tolerance", 0.5}};
  j["herd"]["flocking"] = {{"tolerance", 0.5}};
  j["herd"]["walls"] = {{"range", 0.7}};
  j["herders"]["unicycle_offset"] = 0.1;
  const json changed = to_json(parse_scenario(j, "mem.json"));
  EXPECT_EQ(changed["simulation"]["threads"], 2);
  EXPECT_EQ(changed["goal"]["tolerance"], 0.5);
  EXPECT_EQ(changed["herd"]["flocking"]["tolerance"], 0.5);
  EXPECT_EQ(changed["herd"]["walls"], json({{"response", "none"}, {"range", 0.7}}));  // a changed section: whole
  EXPECT_EQ(changed["herders"]["unicycle_offset"], 0.1);
  EXPECT_EQ(to_json(parse_scenario(changed, "mem.json")), changed);
}

std::vector<std::string> shipped_scenarios() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(std::string(HERD_DATA_DIR) + "/scenarios"))
    if (e.path().extension() == ".json") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

json read_json(const std::string& file) {
  std::ifstream in(file);
  return json::parse(in);
}

// The dotted keys of a scenario JSON (list items as `list[].key`), sections included.
void dotted_keys(const json& j, const std::string& prefix, std::set<std::string>* out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string k = prefix + it.key();
    out->insert(k);
    if (it->is_object()) dotted_keys(*it, k + ".", out);
    if (it->is_array())
      for (const json& e : *it)
        if (e.is_object()) dotted_keys(e, k + "[].", out);
  }
}

// Every key a shipped scenario or its echo writes is a declared key of the schema (or one of its sections).
TEST(ScenarioSchema, EveryKeyOfAShippedScenarioAndItsEchoIsDeclared) {
  std::set<std::string> declared;
  for (const KeyInfo& k : scenario_keys()) {
    declared.insert(k.key);
    for (std::size_t dot = k.key.find('.'); dot != std::string::npos; dot = k.key.find('.', dot + 1)) {
      std::string section = k.key.substr(0, dot);
      if (section.size() > 2 && section.compare(section.size() - 2, 2, "[]") == 0) section.resize(section.size() - 2);
      declared.insert(section);
    }
  }
  const auto files = shipped_scenarios();
  ASSERT_GT(files.size(), 20u);
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    const json j = read_json(f);
    std::set<std::string> keys;
    dotted_keys(j, "", &keys);
    dotted_keys(to_json(parse_scenario(j, f)), "", &keys);
    for (const std::string& k : keys) EXPECT_TRUE(declared.count(k)) << k << " is not a declared key";
  }
}

// parse -> echo -> parse gives the same scenario (its echo and its resolved initial conditions) for every shipped
// scenario.
TEST(ScenarioSchema, EveryShippedScenarioRoundTrips) {
  for (const std::string& f : shipped_scenarios()) {
    SCOPED_TRACE(f);
    const Scenario a = parse_scenario(read_json(f), f);
    const json echo = to_json(a);
    const Scenario b = parse_scenario(echo, f);
    EXPECT_EQ(to_json(b), echo);
    EXPECT_EQ(b.sheep, a.sheep);
    EXPECT_EQ(b.herders, a.herders);
    EXPECT_EQ(b.model.controller.radius, a.model.controller.radius);
    EXPECT_EQ(b.map.has_value(), a.map.has_value());
    if (a.map) {
      EXPECT_EQ(b.map->resolved_path, a.map->resolved_path);
    }
    EXPECT_EQ(b.mission.waypoints, a.mission.waypoints);
    ASSERT_EQ(b.moving.obstacles.size(), a.moving.obstacles.size());
    for (std::size_t i = 0; i < a.moving.obstacles.size(); ++i) {
      EXPECT_EQ(b.moving.obstacles[i].t, a.moving.obstacles[i].t);
      EXPECT_EQ(b.moving.obstacles[i].loop, a.moving.obstacles[i].loop);
    }
  }
}

// Each cross-key rule (a named check of its section) refuses its input, naming the key and the rule.
TEST(ScenarioSchema, EachCrossKeyRuleRefusesItsInput) {
  struct Case {
    const char* change;  // merged into minimal()
    const char* key;
    const char* rule;
  };
  const Case cases[] = {
      {R"({"herd": {"count": 3}})", "herd.positions",
       "give either positions or a generator (count with center/spread or box), not both"},
      {R"({"herd": {"placement": "lattice"}})", "herd.positions",
       "give either positions or a generator (count with center/spread or box), not both"},
      {R"({"herd": {"positions": null, "center": [1, 1], "spread": 1}})", "herd.count", "is required"},
      {R"({"herd": {"positions": null, "count": 3}})", "herd.positions",
       "is required (or a generator: count with center and spread, or count with box)"},
      {R"({"herd": {"positions": null, "count": 3, "center": [1, 1], "placement": "lattice"}})", "herd.spread",
       "must be > 0 with herd.placement lattice, got 0.0"},
      {R"({"herd": {"positions": null, "count": 3, "box": {"max": [1, 1]}}})", "herd.box.min", "is required"},
      {R"({"herd": {"positions": null, "count": 3, "box": {"min": [1, 1]}}})", "herd.box.max", "is required"},
      {R"({"herd": {"positions": null, "count": 3, "box": {"min": [0, 0], "max": [1, 0]}}})", "herd.box",
       "max must exceed min in every coordinate"},
      {R"({"herd": {"positions": null, "count": 3, "box": {"min": [0, 0], "max": [1, 1]}, "spread": 1}})",
       "herd.spread", "belongs to the center generator, not to herd.box"},
      {R"({"herders": {"positions": [[1, 1]]}})", "herders.positions", "must hold herders.count = 4 positions, got 1"},
      {R"({"herders": {"spread": 0.1, "min_start_distance": 50}})", "herders.spread",
       "no start position at least herders.min_start_distance from every sheep"},
      {R"({"map": {"unknown": "free"}})", "map.file", "is required when map is given"},
      {R"({"map": {"file": "m.yaml", "bounds": {"max": [1, 1]}}})", "map.bounds.min", "is required"},
      {R"({"map": {"file": "m.yaml", "bounds": {"min": [0, 0], "max": [1, 0]}}})", "map.bounds.max",
       "must exceed map.bounds.min on every axis"},
      {R"({"moving_obstacles": [{"radius": 1, "path": [[0, 1, 1], [1, 2, 2]], "repeat": "loop"}]})",
       "moving_obstacles[0].repeat",
       "\"loop\" needs a closed path of at least 2 points (the last point equal to the first)"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.change);
    json j = minimal();
    j.merge_patch(json::parse(c.change));
    try {
      parse_scenario(j, "mem.json");
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), c.key);
      EXPECT_EQ(e.rule(), c.rule);
    }
  }
}

// The resolved keys echo what the parser drew and read: generator -> positions, heading -> orientation, map path.
TEST(ScenarioSchema, ResolvedKeysEchoAsTheirResult) {
  json j = minimal();
  j.merge_patch(json::parse(R"({"herd": {"positions": null, "count": 5, "center": [3, 3], "spread": 1},
                                "controller": {"initial_heading": 0.5},
                                "map": {"file": "m.yaml", "bounds": {"min": [0, 0], "max": [9, 9]}},
                                "waypoints": []})"));
  const Scenario sc = parse_scenario(j, "dir/x.json");
  const json e = to_json(sc);
  EXPECT_EQ(e["herd"]["positions"].size(), 5u);
  EXPECT_FALSE(e["herd"].contains("count"));
  EXPECT_FALSE(e["herd"].contains("spread"));
  EXPECT_EQ(e["controller"]["initial_orientation"], json::array({0.0, 0.0, 0.5}));
  EXPECT_FALSE(e["controller"].contains("initial_heading"));
  EXPECT_EQ(e["map"], json::parse(R"({"file": "m.yaml", "unknown": "obstacle",
                                      "bounds": {"min": [0.0, 0.0], "max": [9.0, 9.0]}})"));
  EXPECT_EQ(sc.map->resolved_path, "dir/m.yaml");
  EXPECT_EQ(e["waypoints"], json::array());  // given empty: no planning, and echoed so
  EXPECT_FALSE(e.contains("moving_obstacles"));
  EXPECT_TRUE(sc.radius_from_footprint);
  EXPECT_EQ(e["controller"]["radius"], sc.model.controller.radius);
}

}  // namespace
}  // namespace herd::mission
