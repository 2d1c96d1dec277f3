// `herd summarize RESULTS.jsonl... [--by KEY]... [--success held|reached|within:D] [--format table|json|csv] [-o OUT]`:
// success rate with a 95% Wilson interval and quantiles of time to goal and final distance, per sweep value.
#include <iostream>
#include <map>
#include <memory>

#include "herd/mission/records.h"
#include "herd/mission/results_file.h"
#include "herd/mission/statistics.h"
#include "apps/commands.h"
#include "apps/common.h"

namespace herd::app {

namespace {
struct SummarizeArgs {
  std::vector<std::string> inputs;
  std::vector<std::string> by;
  std::string format{"table"};
  std::string success{"held"};
  std::string output{"-"};
};
}  // namespace

void add_summarize_command(CLI::App& app, CommandRunner& runner) {
  auto* cmd = app.add_subcommand(
      "summarize", "Success rate (95% Wilson interval) and quantiles of time to goal and final distance per sweep value");
  auto a = std::make_shared<SummarizeArgs>();
  cmd->add_option("results", a->inputs, "Results files of herd batch (several: shards of one batch)")->required();
  cmd->add_option("--by", a->by, "Group by this swept key (repeatable; default: every swept key)")
      ->expected(1)
      ->take_all();
  cmd->add_option("--format", a->format, "table (default), json or csv")
      ->check(CLI::IsMember({"table", "json", "csv"}));
  cmd->add_option("--success", a->success,
                  "held (default: status reached_goal, i.e. at the goal when the run ended), reached (the goal was "
                  "reached at some time), within:D (final offset-point distance <= D metres)");
  cmd->add_option("-o,--output", a->output, "Output path (default: stdout)");
  cmd->callback([&runner, a] {
    runner = [a] {
      refuse_output_over_input(a->output, a->inputs);
      SummaryOptions opt;
      opt.by = a->by;
      opt.success = parse_success_rule(a->success);
      std::vector<nlohmann::json> trials;
      std::map<std::string, std::size_t> index;
      std::string fingerprint, first;
      std::size_t conflicts = 0;
      for (const auto& path : a->inputs) {
        const ResultsFile rf = read_results(path);
        if (rf.partial_last_line) print_line("herd: warning: " + path + ": ignoring a partial last line");
        for (const auto& h : rf.headers) {
          const std::string fp = batch_header_from_json(h, path).fingerprint;  // checked when read
          if (fingerprint.empty()) {
            fingerprint = fp;
            first = path;
          } else if (fp != fingerprint) {
            throw InputError(path, "fingerprint", "holds results of a different scenario (fingerprint " + fp + ") than " + first +
                             " (" + fingerprint + ")");
          }
        }
        for (const auto& t : rf.trials) {
          const auto [it, inserted] = index.emplace(trial_key(t), trials.size());
          if (inserted) trials.push_back(t);
          else if (trials[it->second] != t) ++conflicts;
        }
      }
      if (conflicts) print_line("herd: warning: " + std::to_string(conflicts) + " repeated trial(s) differ; kept the first");
      if (trials.empty()) throw InputError(a->inputs.front(), "", "no trial lines to summarize");
      const nlohmann::json s = summarize(trials, opt);
      std::string text;
      if (a->format == "json") text = s.dump(1) + "\n";
      else if (a->format == "csv") text = summary_csv(s);
      else text = summary_table(s);
      write_atomic(a->output, text);
      return kOk;
    };
  });
}

}  // namespace herd::app
