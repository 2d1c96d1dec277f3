// The scenario schema (mission/scenario.cc): docs/scenario.md's key table says what the schema declares, every
// declared key is validated under its own name, and the echo leaves out only what its one rule says.
#include <gtest/gtest.h>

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
  // Keys the parser reads by hand (positions, placement, the footprint radius, the initial orientation).
  const std::set<std::string> by_hand{"herd.positions", "herders.positions", "herders.placement", "herders.spread",
                                      "herders.min_start_distance", "controller.radius", "controller.initial_heading",
                                      "controller.initial_orientation"};
  std::set<std::string> schema_keys;
  for (const KeyInfo& k : scenario_keys()) schema_keys.insert(k.key);
  for (const auto& kv : rows) {
    const std::string& key = kv.first;
    if (sections.count(key.substr(0, key.find('.'))) && key.find('`') == std::string::npos) {
      EXPECT_TRUE(schema_keys.count(key) || by_hand.count(key)) << key << ": in the table but not in the schema";
    }
  }
}

// Every key of the schema refuses a value of the wrong type, and the error names that key.
TEST(ScenarioSchema, EveryKeyRefusesAWrongTypeUnderItsOwnName) {
  int checked = 0;
  for (const KeyInfo& k : scenario_keys()) {
    json j = minimal();
    const json bad = k.type == "string" ? json(k.choices.empty() ? json(3) : json("no-such-value")) : json("x");
    set_dotted(&j, k.key, bad);
    try {
      parse_scenario(j, "mem.json");
      ADD_FAILURE() << k.key << " accepted " << bad.dump();
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), k.key);
      EXPECT_EQ(e.file(), "mem.json");
      ++checked;
    }
  }
  EXPECT_GT(checked, 60);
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

}  // namespace
}  // namespace herd::mission
