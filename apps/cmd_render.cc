// `herd render RESULT.json|RESULTS.jsonl -o PICTURE.svg`: a picture for review (docs/render.md). Thin caller of
// herd::render.
#include <iostream>
#include <memory>
#include <string>

#include "herd/apps/commands.h"
#include "herd/apps/common.h"
#include "herd/render/render.h"

namespace herd::app {

void add_render_command(CLI::App& app, CommandRunner& runner) {
  auto* cmd = app.add_subcommand("render", "Draw a result JSON (map, route, trajectories, ||p||) or a batch JSONL "
                                           "(success rate per swept value, ||p||(t)) as a self-contained SVG");
  auto input = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>("-");
  auto options = std::make_shared<render::RenderOptions>();
  cmd->add_option("input", *input, "Result JSON (herd run/plan/simulate) or batch results JSONL (herd batch)")
      ->required();
  cmd->add_option("-o,--output", *output, "SVG path (default: stdout)");
  cmd->add_option("--map", options->map_path,
                  "Map file to draw instead of the result's map.file (which is resolved against scenario_file's "
                  "folder, then the result's folder, then the working folder)");
  cmd->add_option("--max-points", options->max_points, "Most points drawn per trajectory or curve")
      ->check(CLI::Range(static_cast<std::size_t>(2), static_cast<std::size_t>(1000000)))
      ->capture_default_str();
  cmd->add_option("--max-curves", options->max_curves, "Most ||p||(t) curves drawn for a batch")
      ->check(CLI::Range(static_cast<std::size_t>(1), static_cast<std::size_t>(100000)))
      ->capture_default_str();
  cmd->add_flag("!--no-map-clearance", options->map_clearance,
                "Do not compute clearance over time from the map when the result has no per-sample clearance");
  cmd->add_flag("--crop", options->crop_to_run,
                "Frame the route, the trajectories and the goal only (default: the whole map)");
  cmd->add_flag("--full-projection", options->full_projection,
                "3-D: project the obstacles of the whole map (default: only the slab of heights (top view) and of "
                "y (side view) that the route and the trajectories occupy, widened by the footprint)");
  cmd->callback([&runner, input, output, options] {
    runner = [input, output, options] {
      const render::RenderedSvg pic = render::render_file_svg(*input, *options);
      for (const auto& w : pic.warnings) std::cerr << "herd: warning: " << *input << ": " << w << "\n";
      write_atomic(*output, pic.svg);
      return kOk;
    };
  });
}

}  // namespace herd::app
