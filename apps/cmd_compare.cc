// `herd compare EXPERIMENT.json -o DIR [--trials N] [--jobs J] [--shard I/N]`: strategies x herd models x scenarios x trials as
// resumable batches, and one table (DIR/compare.json, DIR/compare.md). docs/strategies.md.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "apps/common.h"
#include "herd/mission/compare.h"

namespace herd::app {

void add_compare_command(CLI::App& app, CommandRunner& runner) {
  auto* cmd = app.add_subcommand("compare", "Compare herder strategies and herd models over scenarios and trials");
  struct Args {
    std::string experiment, dir;
    int trials{0}, jobs{0};
    std::string shard{"0/1"};
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("experiment", a->experiment, "Experiment JSON (docs/strategies.md)")->required();
  cmd->add_option("-o,--output", a->dir, "Output folder: a JSONL per cell, compare.json, compare.md")->required();
  cmd->add_option("--trials", a->trials, "Trials per cell (default: the experiment's)")->check(CLI::Range(1, 1000000));
  cmd->add_option("--jobs", a->jobs, "Worker threads (default: one per core)")->check(CLI::Range(0, 1024));
  cmd->add_option("--shard", a->shard,
                  "I/N: run only share I of every cell's trials into DIR/CELL.shard-I-of-N.jsonl (no table); a run "
                  "without --shard merges the shares and writes the table");
  cmd->callback([&runner, a] {
    runner = [a] {
      const std::string table_base = (std::filesystem::path(a->dir) / "compare").string();
      refuse_output_over_input(table_base + ".json", {a->experiment});
      refuse_output_over_input(table_base + ".md", {a->experiment});
      CompareSpec spec;
      spec.experiment = read_scenario_file(a->experiment);
      spec.file = a->experiment;
      spec.dir = a->dir;
      spec.trials = a->trials;
      spec.shard = parse_shard(a->shard);
      WorldCache worlds;
      BatchControl control;
      control.jobs = a->jobs;
      install_interrupt_handler();
      control.cancel = interrupt_flag();
      const nlohmann::json table = run_compare(spec, worlds, control);
      if (table.contains("shard")) {
        StderrLine() << "herd: compare: shard " << a->shard << " done in " << a->dir
                     << "; run without --shard (the shares in one folder) to merge them and write the table\n";
        return kOk;
      }
      const std::string base = (std::filesystem::path(a->dir) / "compare").string();
      write_atomic(base + ".json", table.dump(1) + "\n");
      write_atomic(base + ".md", compare_markdown(table));
      StderrLine() << "herd: compare: " << table["rows"].size() << " cells -> " << base << ".json, " << base << ".md\n";
      return kOk;
    };
  });
}

}  // namespace herd::app
