// `herd view RESULT.json|RESULTS.jsonl -o RUN.html`: the run as one self-contained animated page
// (docs/viewer.md). Thin caller of herd::render.
#include <iostream>
#include <memory>
#include <string>

#include "apps/commands.h"
#include "apps/common.h"
#include "herd/render/view.h"

namespace herd::app {

void add_view_command(CLI::App& app, CommandRunner& runner) {
  auto* cmd = app.add_subcommand("view", "Write a run (result JSON) as one self-contained animated HTML page: map, "
                                         "route, herd and herders over time, time series; a batch JSONL as its "
                                         "charts and one trial re-run and animated");
  auto input = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  auto options = std::make_shared<render::ViewOptions>();
  cmd->add_option("input", *input, "Result JSON (herd run/plan/simulate) or batch results JSONL (herd batch)")
      ->required();
  cmd->add_option("-o,--output", *output, "HTML path ('-': stdout)")->required();
  cmd->add_option("--map", options->map_path, "Map file to draw instead of the result's map.file");
  cmd->add_option("--trial", options->trial,
                  "Batch: the trial to re-run and animate: its index, worst (a failure farthest from the goal, else "
                  "the slowest success) or best")
      ->capture_default_str();
  cmd->add_option("--max-frames", options->max_frames, "Most animation frames kept (samples evenly decimated)")
      ->check(CLI::Range(static_cast<std::size_t>(2), static_cast<std::size_t>(100000)))
      ->capture_default_str();
  cmd->callback([&runner, input, output, options] {
    runner = [input, output, options] {
      refuse_output_over_input(*output, {*input});
      const render::ViewPage page = render::view_file_html(*input, *options);
      for (const auto& w : page.warnings) print_line("herd: warning: " + *input + ": " + w);
      write_atomic(*output, page.html);
      return kOk;
    };
  });
}

}  // namespace herd::app
