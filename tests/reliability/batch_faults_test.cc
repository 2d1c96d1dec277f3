// Batches under faults (docs/reliability.md): SIGINT/SIGTERM stop cleanly, kill -9 at random moments then resume
// gives every trial exactly once and the same lines as an uninterrupted run, a full disk is exit 3 with the file
// still whole lines and resumable, and a scenario file changed under a running batch never mixes trials.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>

#include <cstring>
#include <map>
#include <random>
#include <string>
#include <thread>

#include "herd/mission/results_file.h"
#include "tests/reliability/support.h"

namespace herd::reliability_test {
namespace {

using nlohmann::json;

// The lines an uninterrupted run writes, computed once per scenario text and trial count.
std::vector<std::string> reference_lines(const std::string& scenario, int trials) {
  static std::map<std::string, std::vector<std::string>> cache;
  const std::string key = scenario + "#" + std::to_string(trials);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  TempDir dir("reference");
  write_file(dir.file("s.json"), scenario);
  const auto r = run_herd("batch " + q(dir.file("s.json")) + " --trials " + std::to_string(trials) + " -j 2 -q -o " +
                              q(dir.file("r.jsonl")),
                          dir);
  EXPECT_EQ(r.code, 0) << r.err;
  return cache[key] = sorted_trial_lines(dir.file("r.jsonl"));
}

// Every line of the file is whole, the file reads back without repair, and holds `trials` distinct trials at most.
void expect_whole_lines(const std::string& path) {
  const std::string text = read_file(path);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "the last line is cut";
  const mission::ResultsFile rf = mission::read_results(path);
  EXPECT_FALSE(rf.partial_last_line);
  EXPECT_EQ(rf.headers.size(), 1u);
  std::set<std::string> keys;
  for (const auto& t : rf.trials) EXPECT_TRUE(keys.insert(mission::trial_key(t)).second) << t.dump();
}

// Each line written is the uninterrupted run's line for that trial.
void expect_subset_of(const std::vector<std::string>& lines, const std::vector<std::string>& reference) {
  for (const auto& l : lines)
    EXPECT_TRUE(std::binary_search(reference.begin(), reference.end(), l)) << "a line differs: " << l.substr(0, 160);
}

void stop_cleanly_on(int sig) {
  TempDir dir(std::string("signal") + std::to_string(sig));
  const std::string sc = dir.file("s.json"), out = dir.file("r.jsonl");
  const int trials = 120;
  write_file(sc, slow_scenario());
  const auto reference = reference_lines(slow_scenario(), trials);
  Spawned batch({"batch", sc, "--trials", std::to_string(trials), "-j", "2", "-q", "-o", out}, dir.file("err"));
  ASSERT_TRUE(batch.ok());
  wait_for_lines(out, 8);
  batch.signal(sig);
  const int code = batch.wait();
  const std::size_t kept = sorted_trial_lines(out).size();
  if (code == 0 && kept == static_cast<std::size_t>(trials)) GTEST_SKIP() << "the batch finished before the signal";
  EXPECT_EQ(code, 130) << read_file(dir.file("err"));
  EXPECT_NE(read_file(dir.file("err")).find("resume"), std::string::npos) << read_file(dir.file("err"));
  expect_whole_lines(out);
  expect_subset_of(sorted_trial_lines(out), reference);
  const auto resumed =
      run_herd("batch " + q(sc) + " --trials " + std::to_string(trials) + " -j 2 -o " + q(out), dir, "resume");
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find(std::to_string(kept) + " already done"), std::string::npos) << resumed.err;
  EXPECT_EQ(sorted_trial_lines(out), reference);
}

TEST(BatchFaults, SigintStopsCleanlyAndResumes) { stop_cleanly_on(SIGINT); }
TEST(BatchFaults, SigtermStopsCleanlyAndResumes) { stop_cleanly_on(SIGTERM); }

TEST(BatchFaults, KilledAtRandomMomentsThenResumedEqualsAnUninterruptedRun) {
  TempDir dir("kill9");
  const std::string sc = dir.file("s.json"), out = dir.file("r.jsonl");
  const int trials = 150;
  write_file(sc, slow_scenario(4));
  const auto reference = reference_lines(slow_scenario(4), trials);
  std::mt19937 rng(20240917);  // the moments are random but the same on every run of the test
  std::uniform_int_distribution<int> delay_ms(5, 250);
  int kills = 0;
  for (int round = 0; round < 6 && sorted_trial_lines(out).size() < static_cast<std::size_t>(trials); ++round) {
    Spawned batch({"batch", sc, "--trials", std::to_string(trials), "-j", "2", "-q", "-o", out}, dir.file("err"));
    ASSERT_TRUE(batch.ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
    if (batch.finished()) break;
    batch.signal(SIGKILL);
    batch.wait();
    ++kills;
    expect_subset_of(sorted_trial_lines(out), reference);  // a cut last line is not counted
  }
  const auto resumed = run_herd("batch " + q(sc) + " --trials " + std::to_string(trials) + " -j 2 -q -o " + q(out), dir);
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  expect_whole_lines(out);
  EXPECT_EQ(sorted_trial_lines(out), reference) << "after " << kills << " kills";
  EXPECT_GE(kills, 1);
}

TEST(BatchFaults, FullDiskExitsThreeKeepsWholeLinesAndResumes) {
  if (!can_mount_tmpfs()) GTEST_SKIP() << "cannot mount a small tmpfs here (needs root and a private mount namespace)";
  TempDir dir("enospc");
  const std::string sc = dir.file("s.json"), copy = dir.file("copy.jsonl");
  const int trials = 400;  // ~160 kB of lines into a 64 kB file system
  write_file(sc, small_scenario(20.0));
  const auto reference = reference_lines(small_scenario(20.0), trials);
  fs::create_directories(dir.file("mnt"));
  // A private mount namespace: the tmpfs vanishes with the shell, whatever happens to the test.
  const auto r = run_shell("unshare --mount --propagation private sh -c 'mount -t tmpfs -o size=64k tmpfs \"$1\" && "
                           "\"$2\" batch \"$3\" --trials " + std::to_string(trials) + " -j 2 -q -o \"$1/r.jsonl\"; "
                           "rc=$?; cp \"$1/r.jsonl\" \"$4\"; exit $rc' sh " +
                               q(dir.file("mnt")) + " " + q(HERD_BIN) + " " + q(sc) + " " + q(copy),
                           dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("r.jsonl"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(std::strerror(ENOSPC)), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal"), std::string::npos) << r.err;
  expect_whole_lines(copy);
  const auto kept = sorted_trial_lines(copy);
  EXPECT_GT(kept.size(), 10u);
  EXPECT_LT(kept.size(), static_cast<std::size_t>(trials));
  expect_subset_of(kept, reference);
  // On a disk with room, the same command resumes it.
  const auto resumed = run_herd("batch " + q(sc) + " --trials " + std::to_string(trials) + " -j 2 -o " + q(copy), dir);
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find(std::to_string(kept.size()) + " already done"), std::string::npos) << resumed.err;
  EXPECT_EQ(sorted_trial_lines(copy), reference);
}

TEST(BatchFaults, ScenarioChangedDuringABatchNeverMixesTrials) {
  TempDir dir("changed");
  const std::string sc = dir.file("s.json"), out = dir.file("r.jsonl");
  const int trials = 120;
  write_file(sc, slow_scenario(9));
  const auto reference = reference_lines(slow_scenario(9), trials);
  Spawned batch({"batch", sc, "--trials", std::to_string(trials), "-j", "2", "-q", "-o", out}, dir.file("err"));
  ASSERT_TRUE(batch.ok());
  wait_for_lines(out, 4);
  write_file(sc, slow_scenario(10));  // edited while the batch runs: the batch keeps the scenario it read
  wait_for_lines(out, 8);
  batch.signal(SIGTERM);
  const int code = batch.wait();
  EXPECT_TRUE(code == 130 || code == 0) << read_file(dir.file("err"));
  expect_whole_lines(out);
  expect_subset_of(sorted_trial_lines(out), reference);
  const std::string before = read_file(out);
  // Resuming with the edited file is refused (its fingerprint differs) and leaves the file as it was.
  const auto resumed = run_herd("batch " + q(sc) + " --trials " + std::to_string(trials) + " -q -o " + q(out), dir);
  EXPECT_EQ(resumed.code, 2) << resumed.err;
  EXPECT_EQ(count_lines(resumed.err), 1) << resumed.err;
  EXPECT_NE(resumed.err.find("different scenario"), std::string::npos) << resumed.err;
  EXPECT_EQ(read_file(out), before);
}

}  // namespace
}  // namespace herd::reliability_test
