// herd::render, moving pictures: a run as one self-contained animated HTML page (herd view) and as a video
// encoded by ffmpeg (herd render --video). docs/viewer.md: the page, its controls, its size limits.
#pragma once

#include <atomic>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "herd/mission/result.h"
#include "herd/render/render.h"

namespace herd::render {

//! Options of `herd view`.
struct ViewOptions {
  std::string map_path;                //!< map file overriding the scenario's map.file ("" = from the result)
  std::size_t max_frames{1500};        //!< most animation frames kept (samples evenly decimated)
  std::size_t max_numbers{600000};     //!< most coordinates kept over all frames (fewer frames for big herds)
  std::size_t max_voxels{40000};       //!< 3-D: most obstacle voxels of the rotatable view (coarser beyond)
  std::size_t max_image_side{2048};    //!< map images: cells merged in blocks beyond this many pixels a side
  //! Batches: which trial to re-run and animate: "worst" (default), "best" or a trial index.
  std::string trial{"worst"};
};

//! A page and what was noticed on the way.
struct ViewPage {
  std::string html;
  std::vector<std::string> warnings;   //!< e.g. a map that could not be found, a re-run that differs from its line
};

//! The page of a mission result; `source` is the result's file ("" if none), searched for the map like
//! render_result_svg. Throws InputError for an unusable --map.
ViewPage view_result_html(const mission::Result& result, const std::string& source, const ViewOptions& options = {});

//! The page of RESULT.json, or of RESULTS.jsonl: the batch charts and, below, the chosen trial re-run from the
//! header's scenario with the trial's seed and parameters. Throws InputError naming the file, line and key.
ViewPage view_file_html(const std::string& path, const ViewOptions& options = {});

//! Options of `herd render --video`.
struct VideoOptions {
  std::string map_path;   //!< as RenderOptions::map_path
  double fps{0.0};        //!< frames per second of the video (0: 25 for MP4, 10 for GIF)
  double speedup{10.0};   //!< simulated seconds per video second
  double t_begin{-std::numeric_limits<double>::infinity()};  //!< span of the run shown [s] (clamped to the run)
  double t_end{std::numeric_limits<double>::infinity()};
  int width{960};         //!< frame width [px] (even); the height follows the map's aspect
  bool gif{false};        //!< GIF instead of MP4 (set from the output's extension by write_video_file)
  //! Stops the encoding when set (Ctrl-C, SIGTERM): nothing is written, the temporary files are removed.
  const std::atomic<bool>* cancel{nullptr};
};

//! Most frames of a video (an hour at 25 fps, 4 GB of raw frames at the default width): more is an InputError
//! naming --speedup, --fps and --span.
constexpr std::size_t kMaxVideoFrames = 90000;

//! What a video shows where: frame k is the run at t0 + k * speedup / fps, drawn through `panel`.
struct VideoPlan {
  int width{0}, height{0};
  std::size_t frames{0};
  double fps{0.0};
  double t0{0.0}, t1{0.0};  //!< span shown [s]
  double speedup{1.0};
  PanelTransform panel;     //!< world -> pixel of every frame
  std::vector<std::string> warnings;
  bool cancelled{false};    //!< write_video_file stopped by VideoOptions::cancel: no output written
};

//! The plan of a video of `result` (no encoding). Throws InputError for bad options or a run without samples.
VideoPlan plan_video(const mission::Result& result, const std::string& source, const VideoOptions& options);

//! Draws the frames and encodes them with ffmpeg into `output` (.gif: GIF, else MP4), written atomically (or in
//! place for FIFOs and devices). ffmpeg writes into a private folder made by mkdtemp (mode 0700) under $TMPDIR,
//! removed on every way out (errors, exceptions, cancellation). `progress(done, total)` is called after each frame. Throws InputError for bad
//! options, EnvironmentError when ffmpeg is missing or fails.
VideoPlan write_video_file(const mission::Result& result, const std::string& source, const std::string& output,
                           VideoOptions options, void (*progress)(std::size_t, std::size_t) = nullptr);

}  // namespace herd::render
