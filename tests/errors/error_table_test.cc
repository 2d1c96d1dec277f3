// The error model over the command line: every row of error_table.json (one input per error kind, shared with
// python/tests/test_error_table.py) exits with its code and one stderr line naming file, key and rule.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <type_traits>

#include "herd/control/params.h"
#include "herd/core/error.h"
#include "herd/maps/world.h"
#include "tests/apps/cli_support.h"

namespace herd::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json read_json(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

//! `text` with {dir} and {data} replaced.
std::string expand(std::string text, const std::string& dir) {
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"{dir}", dir}, {"{data}", HERD_DATA_DIR}})
    for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
      text.replace(at, from.size(), to);
  return text;
}

//! Writes the table's `files` into `dir`: a text, or a scenario of data/scenarios with dotted keys set.
void write_files(const json& files, const std::string& dir) {
  for (const auto& [name, f] : files.items()) {
    std::string text;
    if (f.contains("text")) {
      text = f["text"].get<std::string>();
    } else {
      json s = read_json(std::string(HERD_DATA_DIR) + "/scenarios/" + f["scenario"].get<std::string>() + ".json");
      for (const auto& [dotted, v] : f["set"].items()) {
        std::string ptr = "/" + dotted;
        for (auto& c : ptr) c = c == '.' ? '/' : c;
        s[json::json_pointer(ptr)] = v.is_string() ? json(expand(v.get<std::string>(), dir)) : v;
      }
      text = s.dump(2);
    }
    std::ofstream(dir + "/" + name, std::ios::binary) << text;
  }
}

// No error is made of a message alone: each names its file (or source), key and rule.
static_assert(!std::is_constructible_v<Error, std::string>, "a message-only herd::Error");
static_assert(!std::is_constructible_v<InputError, std::string>, "a message-only herd::InputError");
static_assert(!std::is_constructible_v<maps::MapError, std::string>, "a message-only herd::maps::MapError");
static_assert(!std::is_constructible_v<control::ConfigError, std::string>, "a message-only ConfigError");

std::string quoted(const std::string& arg) { return "'" + arg + "'"; }

TEST(ErrorTable, EachKindExitsWithItsCodeAndOneLineNamingFileKeyAndRule) {
  const json table = read_json(HERD_ERROR_TABLE);
  const std::string dir = temp_dir("error_table");
  write_files(table["files"], dir);
  std::set<std::string> kinds;
  for (const auto& c : table["cases"]) {
    SCOPED_TRACE(c["name"].get<std::string>());
    const json& cli = c["cli"];
    std::string args;
    for (const auto& a : cli["args"]) args += " " + quoted(expand(a.get<std::string>(), dir));
    const CliResult r = run_herd(args, "error_table");
    EXPECT_EQ(r.code, cli["exit"].get<int>()) << r.err;
    ASSERT_EQ(count_lines(r.err), 1) << r.err;
    const bool internal = c["kind"] == "internal";
    const std::string prefix = internal ? "herd: internal error: " : "herd: error: ";
    // "FILE: key 'KEY': RULE", the file and rule being prefixes (a path, a line number, an OS error follow).
    const std::string file = expand(cli["file"].get<std::string>(), dir), key = cli["key"].get<std::string>();
    const std::string rule = expand(cli["rule"].get<std::string>(), dir);
    EXPECT_EQ(r.err.rfind(prefix + file, 0), 0u) << r.err;
    if (!key.empty()) EXPECT_NE(r.err.find(": key '" + key + "': " + rule), std::string::npos) << r.err;
    else EXPECT_NE(r.err.find(": " + rule), std::string::npos) << r.err;
    kinds.insert(c["kind"].get<std::string>());
  }
  EXPECT_EQ(kinds, (std::set<std::string>{"input", "environment", "internal"}));
}

TEST(ErrorTable, HerdDemandNamesTheSourceLineAndTheCondition) {
  const int line = __LINE__ + 2;
  try {
    HERD_DEMAND(1 + 1 == 3);
    FAIL() << "HERD_DEMAND(false) returned";
  } catch (const InternalError& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInternal);
    EXPECT_EQ(e.file(), "errors/error_table_test.cc:" + std::to_string(line));
    EXPECT_EQ(e.key(), "1 + 1 == 3");
    EXPECT_EQ(e.rule(), "internal invariant broken (a bug; please report it)");
  }
  EXPECT_NO_THROW(HERD_DEMAND(1 + 1 == 2));
}

}  // namespace
}  // namespace herd::test
