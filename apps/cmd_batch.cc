// `herd batch SCENARIO.json --trials N [--sweep KEY=V1,V2,...]... [--jobs J] [--shard I/N] -o RESULTS.jsonl`:
// Monte-Carlo runs, one JSON line per trial, resumable; `herd batch --merge -o ALL.jsonl SHARD.jsonl...` merges.
// Formats and recipes: docs/batch.md.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>

#include "herd/mission/batch.h"
#include "herd/mission/results_file.h"
#include "apps/commands.h"
#include "apps/common.h"

namespace herd::app {

namespace {
// Usage checks of -o before anything runs: a results file in an existing folder.
void check_output_path(const std::string& output) {
  namespace fs = std::filesystem;
  if (output.empty() || output == "-")
    throw InputError("herd batch", "-o", "a results file is required (batches append to it and resume from it; stdout cannot)");
  std::error_code ec;
  if (fs::is_directory(output, ec)) throw InputError(output, "", "output path is a directory");
  const fs::path out(output);
  const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) throw InputError(output, "", "output folder " + dir.string() + " does not exist");
}
}  // namespace

namespace {
struct BatchArgs {
  std::vector<std::string> inputs;
  int trials{0};
  std::vector<std::string> sweeps;
  int jobs{0};
  std::string shard{"0/1"};
  std::string output;
  bool trajectory{false};
  bool timing{false};
  bool merge{false};
  bool quiet{false};
};
}  // namespace

void add_batch_command(CLI::App& app, CommandRunner& runner) {
  auto* cmd = app.add_subcommand(
      "batch",
      "Monte-Carlo runs of a scenario: sweeps x trials, one JSON line per trial in RESULTS.jsonl (resumable; see "
      "docs/batch.md)");
  auto a = std::make_shared<BatchArgs>();
  cmd->add_option("scenario", a->inputs, "Scenario JSON (with --merge: the results files to merge)")->required();
  cmd->add_option("-n,--trials", a->trials, "Trials per sweep combination (trial i gets a seed from the scenario seed and i)");
  cmd->add_option("--sweep", a->sweeps,
                  "KEY=V1,V2,...: a dotted scenario key and its values (repeatable; the batch is the cartesian "
                  "product), e.g. herd.noise.motion=0,1.5,3")
      ->expected(1)
      ->take_all();
  cmd->add_option("-j,--jobs", a->jobs, "Worker threads (default 0: one per hardware thread)");
  cmd->add_option("--shard", a->shard, "I/N: run only the tasks t with t % N == I, 0 <= I < N (default 0/1)");
  cmd->add_option("-o,--output", a->output, "Results file (JSON lines; appended to, and resumed from)")->required();
  cmd->add_flag("--trajectory", a->trajectory, "Record t and offset_distance (||p||(t)) samples in each line");
  cmd->add_flag("--timing", a->timing, "Add wall_time [s] to each line (lines then differ between runs)");
  cmd->add_flag("--merge", a->merge, "Merge results files (shards, reruns) into -o: one header, each trial once, sorted");
  cmd->add_flag("-q,--quiet", a->quiet, "No progress bar and no closing report");
  cmd->callback([&runner, a] {
    runner = [a] {
      refuse_output_over_input(a->output, a->inputs);
      if (a->merge) {
        if (a->trials != 0 || !a->sweeps.empty())
          throw InputError("herd batch", "--merge", "takes results files and -o only (no --trials or --sweep)");
        const std::size_t n = merge_results(a->inputs, a->output);
        if (!a->quiet) StderrLine() << "herd: batch: merged " << n << " trial lines into " << a->output << "\n";
        return kOk;
      }
      if (a->inputs.size() != 1)
        throw InputError("herd batch", "SCENARIO", "expected one scenario file, got " + std::to_string(a->inputs.size()) +
                         " (use --merge to merge results files)");
      if (a->trials < 1) throw InputError("herd batch", "--trials", "required, must be >= 1, got " + std::to_string(a->trials));
      BatchSpec spec;
      spec.scenario_file = a->inputs.front();
      spec.scenario = read_scenario_file(spec.scenario_file);
      spec.trials = a->trials;
      for (const auto& s : a->sweeps) spec.sweeps.push_back(parse_sweep(s));
      spec.shard = parse_shard(a->shard);
      spec.trajectory = a->trajectory;
      spec.timing = a->timing;
      check_output_path(a->output);
      JsonlFileSink sink(a->output);
      WorldCache worlds;
      Progress progress("batch", 1.0);
      BatchControl control;
      control.jobs = a->jobs;
      if (!a->quiet)
        control.progress = [&progress](std::size_t done, std::size_t total) {
          progress.update(static_cast<double>(done) / static_cast<double>(std::max<std::size_t>(1, total)));
        };
      install_interrupt_handler();
      control.cancel = interrupt_flag();
      const BatchReport r = run_batch(spec, sink, worlds, control);
      progress.finish();
      for (const auto& w : r.warnings) print_line("herd: warning: " + w);
      if (!a->quiet) {
        StderrLine line;
        line << "herd: batch: " << r.tasks << " tasks, " << r.in_shard << " in shard " << a->shard << ", "
             << r.skipped << " already done, " << r.ran << " run -> " << a->output;
        if (sink.repaired()) line << " (discarded a partial last line of " << sink.repaired() << " bytes)";
      }
      if (r.cancelled) {
        StderrLine() << "herd: batch interrupted: " << r.ran << " trials written; run the same command to resume\n";
        return kInterrupted;
      }
      return kOk;
    };
  });
}

}  // namespace herd::app
