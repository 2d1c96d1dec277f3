// `herd render RESULT.json|RESULTS.jsonl -o PICTURE.svg`: a picture for review (docs/render.md). Thin caller of
// herd::render.
#include <iostream>
#include <memory>
#include <string>

#include "apps/commands.h"
#include "apps/common.h"
#include "herd/render/render.h"
#include "herd/render/view.h"

namespace herd::app {
namespace {

//! "A:B" in seconds, either end may be empty ("60:" from 60 s to the end).
void parse_span(const std::string& span, render::VideoOptions* v) {
  const auto colon = span.find(':');
  if (colon == std::string::npos)
    throw InputError("herd render", "--span", "expected START:END in seconds (e.g. 60:120, 60:)");
  bool ok = true;
  try {
    std::size_t used = 0;
    const std::string a = span.substr(0, colon), b = span.substr(colon + 1);
    if (!a.empty()) ok = (v->t_begin = std::stod(a, &used), used == a.size());
    if (ok && !b.empty()) ok = (v->t_end = std::stod(b, &used), used == b.size());
  } catch (const std::exception&) {  // std::stod: not a number, or out of range
    ok = false;
  }
  if (!ok) throw InputError("herd render", "--span", "'" + span + "' is not START:END in seconds");
}

Progress* video_progress = nullptr;
void on_frame(std::size_t done, std::size_t total) {
  if (video_progress) video_progress->update(static_cast<double>(done) / static_cast<double>(total));
}

//! `--video PATH`: the run drawn frame by frame and encoded by ffmpeg.
int write_video(const std::string& input, const std::string& path, render::VideoOptions video, const std::string& span) {
  if (!span.empty()) parse_span(span, &video);
  const mission::Result result = mission::result_from_json(mission::read_json_file(input), input);
  Progress progress("video", 1.0);
  video_progress = &progress;
  install_interrupt_handler();
  video.cancel = interrupt_flag();
  const render::VideoPlan plan = render::write_video_file(result, input, path, video, &on_frame);
  video_progress = nullptr;
  progress.finish();
  if (plan.cancelled) {
    print_line("herd: interrupted: the video was not written");
    return kInterrupted;
  }
  for (const auto& w : plan.warnings) print_line("herd: warning: " + input + ": " + w);
  return kOk;
}

}  // namespace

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
  auto video_path = std::make_shared<std::string>();
  auto video = std::make_shared<render::VideoOptions>();
  auto span = std::make_shared<std::string>();
  cmd->add_option("--video", *video_path,
                  "Write the run as a video instead (RUN.mp4 or RUN.gif, encoded by ffmpeg; docs/viewer.md)");
  cmd->add_option("--fps", video->fps, "Video frames per second (default 25 for MP4, 10 for GIF)");
  cmd->add_option("--speedup", video->speedup, "Simulated seconds per video second")->capture_default_str();
  cmd->add_option("--span", *span, "Part of the run shown, START:END in seconds (either may be empty)");
  cmd->add_option("--width", video->width, "Video width [px]; the height follows the map")->capture_default_str();
  cmd->callback([&runner, input, output, options, video_path, video, span] {
    runner = [input, output, options, video_path, video, span]() -> int {
      refuse_output_over_input(*output, {*input});
      refuse_output_over_input(*video_path, {*input}, "--video");
      if (!video_path->empty()) {
        video->map_path = options->map_path;
        return write_video(*input, *video_path, *video, *span);
      }
      const render::RenderedSvg pic = render::render_file_svg(*input, *options);
      for (const auto& w : pic.warnings) print_line("herd: warning: " + *input + ": " + w);
      write_atomic(*output, pic.svg);
      return kOk;
    };
  });
}

}  // namespace herd::app
