// CLI tests of `herd batch` and `herd summarize` (the built binary, HERD_BIN).
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/batch/test_support.h"

extern char** environ;

namespace herd::app {
namespace {

using nlohmann::json;
using test::run_herd;
using test::TempDir;

std::string q(const std::string& s) { return "'" + s + "'"; }

TEST(BatchCli, JobsAndShardsGiveTheSameTrialLines) {
  TempDir dir("jobs");
  const std::string sc = dir.file("s.json"), err = dir.file("err");
  test::write_file(sc, test::small_scenario(15.0));
  const std::string common = "batch " + q(sc) + " --trials 5 --sweep herd.noise.motion=0,1.5 --sweep controller.gain=0.1,0.2 -q";
  ASSERT_EQ(run_herd(common + " -j 1 -o " + q(dir.file("j1.jsonl")), err).code, 0);
  ASSERT_EQ(run_herd(common + " -j 2 -o " + q(dir.file("j2.jsonl")), err).code, 0);
  ASSERT_EQ(run_herd(common + " --shard 0/2 -o " + q(dir.file("s0.jsonl")), err).code, 0);
  ASSERT_EQ(run_herd(common + " --shard 1/2 -j 2 -o " + q(dir.file("s1.jsonl")), err).code, 0);
  const auto j1 = test::sorted_trial_lines(dir.file("j1.jsonl"));
  ASSERT_EQ(j1.size(), 20u);
  EXPECT_EQ(test::sorted_trial_lines(dir.file("j2.jsonl")), j1);
  const auto s0 = test::sorted_trial_lines(dir.file("s0.jsonl")), s1 = test::sorted_trial_lines(dir.file("s1.jsonl"));
  EXPECT_EQ(s0.size(), 10u);
  EXPECT_EQ(s1.size(), 10u);
  const auto merged = dir.file("merged.jsonl");
  ASSERT_EQ(run_herd("batch --merge -q -o " + q(merged) + " " + q(dir.file("s0.jsonl")) + " " + q(dir.file("s1.jsonl")), err).code, 0)
      << test::read_file(err);
  EXPECT_EQ(test::sorted_trial_lines(merged), j1);
  EXPECT_EQ(test::lines_of(merged).size(), 21u);  // one header
  // Summaries of the merge, of cat'ed shards and of the single run agree.
  const std::string cat = dir.file("cat.jsonl");
  test::write_file(cat, test::read_file(dir.file("s0.jsonl")) + test::read_file(dir.file("s1.jsonl")));
  ASSERT_EQ(run_herd("summarize --format json " + q(merged) + " -o " + q(dir.file("m.json")), err).code, 0);
  ASSERT_EQ(run_herd("summarize --format json " + q(cat) + " -o " + q(dir.file("c.json")), err).code, 0);
  ASSERT_EQ(run_herd("summarize --format json " + q(dir.file("j1.jsonl")) + " -o " + q(dir.file("1.json")), err).code, 0);
  EXPECT_EQ(test::read_file(dir.file("m.json")), test::read_file(dir.file("1.json")));
  EXPECT_EQ(test::read_file(dir.file("c.json")), test::read_file(dir.file("1.json")));
  const json s = json::parse(test::read_file(dir.file("1.json")));
  EXPECT_EQ(s["groups"].size(), 4u);
  ASSERT_EQ(run_herd("summarize --by herd.noise.motion --format csv " + q(merged) + " -o " + q(dir.file("s.csv")), err).code, 0);
  EXPECT_EQ(test::lines_of(dir.file("s.csv")).size(), 3u);  // header + two noise levels
}

TEST(BatchCli, KilledBatchResumesWithEveryTrialOnce) {
  TempDir dir("kill");
  const std::string sc = dir.file("s.json"), out = dir.file("r.jsonl"), err = dir.file("err");
  // 3-D, m = 7, 60 s trials: a few ms each, so the kill lands mid-batch.
  test::write_file(sc, R"({"dimension": 3, "goal": {"position": [0, 0, 0]},
    "herd": {"count": 1, "box": {"min": [-8, -8, -8], "max": [8, 8, 8]}}, "herders": {"count": 7},
    "simulation": {"duration": 60.0, "seed": 9, "stop_at_goal": false}})");
  const int trials = 60;
  const std::string ntrials = std::to_string(trials);
  std::vector<std::string> args{HERD_BIN, "batch", sc, "--trials", ntrials, "-j", "1", "-q", "-o", out};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, HERD_BIN, nullptr, nullptr, argv.data(), environ), 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (test::lines_of(out).size() < 6 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::size_t after_kill = test::sorted_trial_lines(out).size();
  EXPECT_GE(after_kill, 5u);
  if (after_kill >= static_cast<std::size_t>(trials)) GTEST_SKIP() << "the batch finished before the kill";
  const auto rerun = run_herd("batch " + q(sc) + " --trials " + ntrials + " -j 2 -o " + q(out), err);
  ASSERT_EQ(rerun.code, 0) << rerun.err;
  EXPECT_NE(rerun.err.find(std::to_string(after_kill) + " already done"), std::string::npos) << rerun.err;
  const auto lines = test::sorted_trial_lines(out);
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(trials));
  std::vector<int> seen(trials, 0);
  for (const auto& l : lines) ++seen.at(json::parse(l)["trial"].get<int>());
  for (int i = 0; i < trials; ++i) EXPECT_EQ(seen[i], 1) << "trial " << i;
}

TEST(BatchCli, BadInputExitsTwoWithAClearMessage) {
  TempDir dir("bad");
  const std::string sc = dir.file("s.json"), out = dir.file("r.jsonl"), err = dir.file("err");
  test::write_file(sc, test::small_scenario(5.0));
  const std::string base = "batch " + q(sc) + " --trials 2 -o " + q(out) + " ";
  struct Case {
    std::string args, needle;
  };
  const std::vector<Case> cases{
      {"--sweep herd.noise.motio=1", "herd.noise.motio"},
      {"--sweep herd.noise.motion=loud", "must be a number"},
      {"--sweep herd.noise.motion=-1", "herd.noise.motion"},
      {"--sweep herd.noise.distribution=normal", "herd.noise.distribution"},
      {"--sweep herd.noise.motion", "KEY=V1,V2"},
      {"--sweep simulation.seed=1,2", "simulation.seed"},
      {"--shard 2/2", "shard"},
      {"--shard 1/0", "shard"},
      {"--shard x", "shard"},
      {"--jobs -1", "jobs"},
  };
  for (const auto& c : cases) {
    const auto r = run_herd(base + c.args, err);
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(test::fs::exists(out)) << c.args;
  }
  EXPECT_EQ(run_herd("batch " + q(sc) + " --trials 0 -o " + q(out), err).code, 2);
  EXPECT_EQ(run_herd("batch " + q(dir.file("missing.json")) + " --trials 1 -o " + q(out), err).code, 2);
  EXPECT_EQ(run_herd("batch " + q(sc) + " --trials 1 -o " + q(dir.file("no/such/dir/r.jsonl")), err).code, 2);
  EXPECT_EQ(run_herd("summarize " + q(dir.file("missing.jsonl")), err).code, 2);
  test::write_file(dir.file("junk.jsonl"), "hello\nworld\n");
  const auto junk = run_herd("summarize " + q(dir.file("junk.jsonl")), err);
  EXPECT_EQ(junk.code, 2);
  EXPECT_NE(junk.err.find("junk.jsonl:1"), std::string::npos) << junk.err;
  // Mixing two scenarios in one results file is refused.
  ASSERT_EQ(run_herd(base + "-q", err).code, 0);
  const std::string other = dir.file("other.json");
  test::write_file(other, test::small_scenario(6.0));
  const auto mix = run_herd("batch " + q(other) + " --trials 2 -o " + q(out), err);
  EXPECT_EQ(mix.code, 2);
  EXPECT_NE(mix.err.find("different scenario"), std::string::npos) << mix.err;
  const auto by = run_herd("summarize --by controller.gain " + q(out), err);
  EXPECT_EQ(by.code, 2);
  EXPECT_NE(by.err.find("controller.gain"), std::string::npos) << by.err;
}

TEST(BatchCli, ExperimentSetUpsParse) {
  TempDir dir("experiments");
  const std::string err = dir.file("err");
  for (const char* name : {"table1.json", "table2.json", "fig5.json"}) {
    const std::string sc = std::string(HERD_DATA_DIR) + "/experiments/" + name;
    const auto r = run_herd("batch " + q(sc) + " --trials 1 -q --sweep simulation.duration=1 -o " +
                                q(dir.file(std::string(name) + "l")), err);
    EXPECT_EQ(r.code, 0) << name << ": " << r.err;
  }
}

}  // namespace
}  // namespace herd::app
