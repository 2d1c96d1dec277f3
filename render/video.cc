// herd render --video: frames drawn directly into RGB rasters and piped to ffmpeg (MP4 or GIF).
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "herd/core/error.h"
#include "herd/mission/io.h"
#include "render/map_layers.h"
#include "render/panels.h"
#include "render/raster.h"
#include "render/run_view.h"
#include "herd/render/view.h"

namespace herd::render {
namespace fs = std::filesystem;
using namespace detail;

namespace {

constexpr int kBar = 8;  // progress bar under the map [px]

//! The plan and the map it was made with.
struct Prepared {
  VideoPlan plan;
  RunView run;
  MapData map;
};

//! A whole number of any size as digits ("224463", "1e+30" beyond 1e18).
std::string whole(double v) {
  std::ostringstream os;
  if (std::abs(v) < 1e18) os << std::fixed << std::setprecision(0);
  os << v;
  return os.str();
}

void check_options(const VideoOptions& o) {
  if (!(o.fps > 0.0 && o.fps <= 120.0)) throw InputError("herd render", "--fps", "must be in (0, 120], got " + std::to_string(o.fps));
  if (!(o.speedup > 0.0 && std::isfinite(o.speedup)))
    throw InputError("herd render", "--speedup", "must be a positive number, got " + std::to_string(o.speedup));
  if (o.width < 64 || o.width > 4096) throw InputError("herd render", "--width", "must be in [64, 4096] px");
  if (!(o.t_begin < o.t_end)) throw InputError("herd render", "--span", "the span's start must come before its end");
}

Prepared prepare(const mission::Result& result, const std::string& source, VideoOptions o) {
  if (o.fps == 0.0) o.fps = o.gif ? 10.0 : 25.0;
  check_options(o);
  Prepared p;
  p.run = make_run_view(result);
  const RunView& r = p.run;
  if (r.t.size() < 2) throw InputError(source, "simulation.trajectory", "a video needs a recorded trajectory (2 samples at least)");
  RenderOptions ro;
  ro.map_path = o.map_path;
  p.map = load_map(r, source, ro, run_slabs(r, ro), [&](const std::string& w) { p.plan.warnings.push_back(w); });
  VideoPlan& v = p.plan;
  v.t0 = std::max(r.t.front(), o.t_begin);
  v.t1 = std::min(r.t.back(), o.t_end);
  if (!(v.t0 < v.t1))
    throw InputError("herd render", "--span", "the span misses the run (" + std::to_string(r.t.front()) + " s to " +
                                       std::to_string(r.t.back()) + " s)");
  v.fps = o.fps;
  v.speedup = o.speedup;
  const double frames = std::floor((v.t1 - v.t0) / o.speedup * o.fps + 1e-9) + 1.0;
  if (!(frames <= static_cast<double>(kMaxVideoFrames)))
    throw InputError("herd render", "--speedup", "the video would have " + whole(frames) + " frames, more than the " +
                                          "limit of " + std::to_string(kMaxVideoFrames) +
                                          " (raise --speedup, lower --fps or shorten --span)");
  v.frames = static_cast<std::size_t>(frames);
  const Extent e = panel_extent(r, p.map, ro);
  PanelTransform& T = v.panel;
  T.name = r.dim == 2 ? "map" : "top";
  T.u_min = e.lo[0], T.u_max = e.hi[0], T.v_min = e.lo[1], T.v_max = e.hi[1];
  v.width = o.width / 2 * 2;
  T.scale = v.width / (T.u_max - T.u_min);
  v.height = static_cast<int>(std::ceil(T.height())) + kBar;
  v.height += v.height % 2;
  return p;
}

//! Positions of frames `f` at time t, linearly interpolated between samples.
std::vector<P> at_time(const std::vector<double>& t, const std::vector<std::vector<P>>& f, double time) {
  if (f.empty()) return {};
  const auto it = std::upper_bound(t.begin(), t.end(), time);
  if (it == t.begin()) return f.front();
  if (it == t.end()) return f.back();
  const std::size_t k = static_cast<std::size_t>(it - t.begin()) - 1;
  const double w = (time - t[k]) / (t[k + 1] - t[k]);
  std::vector<P> out = f[k];
  for (std::size_t i = 0; i < out.size(); ++i)
    for (int c = 0; c < 3; ++c) out[i][c] += w * (f[k + 1][i][c] - f[k][i][c]);
  return out;
}

//! The still part of every frame: map cells, corridor, route, goal.
Raster background(const Prepared& p) {
  namespace col = render_colors;
  const VideoPlan& v = p.plan;
  const PanelTransform& T = v.panel;
  Raster img(v.width, v.height, col::kOutside);
  if (p.map.loaded && !p.map.layers.empty()) {
    const Layer& L = p.map.layers[0];
    const RenderColor* state[3] = {&col::kBackground, &col::kOccupied, &col::kUnknown};
    for (int y = 0; y < v.height - kBar; ++y)
      for (int x = 0; x < v.width; ++x) {
        const double u = T.u_min + (x + 0.5) / T.scale, w = T.v_max - (y + 0.5) / T.scale;
        const int i = static_cast<int>(std::floor((u - L.origin_u) / L.res));
        const int j = static_cast<int>(std::floor((w - L.origin_v) / L.res));
        if (i >= 0 && j >= 0 && i < L.nu && j < L.nv) img.blend(x, y, *state[L.cells[i + static_cast<std::size_t>(L.nu) * j]]);
      }
  }
  const RunView& r = p.run;
  const auto seg = [&](const std::vector<P>& pts, double w, const RenderColor& c, double a) {
    for (std::size_t k = 1; k < pts.size(); ++k) {
      const auto q0 = T.project(pts[k - 1]), q1 = T.project(pts[k]);
      img.segment(q0[0], q0[1], q1[0], q1[1], w, c, a);
    }
  };
  if (r.footprint) seg(r.route, std::max(1.0, 2.0 * *r.footprint * T.scale), col::kCorridor, 0.35);
  seg(r.route, 2.0, col::kRoute, 1.0);
  const auto g = T.project(r.goal);
  const double gr = std::max(3.0, r.tolerance * T.scale);
  for (int k = 0; k < 64; ++k) {
    const double a0 = 2 * M_PI * k / 64, a1 = 2 * M_PI * (k + 1) / 64;
    img.segment(g[0] + gr * std::cos(a0), g[1] + gr * std::sin(a0), g[0] + gr * std::cos(a1), g[1] + gr * std::sin(a1), 2.0, col::kGoal);
  }
  return img;
}

//! Extends the herd centre's path on `trail` with the samples up to time t (frames come in time order, so each
//! segment is drawn once); `next` is the first sample not drawn yet.
void extend_trail(const Prepared& p, double t, Raster* trail, std::size_t* next) {
  const RunView& r = p.run;
  const PanelTransform& T = p.plan.panel;
  for (; *next < r.t.size() && r.t[*next] <= t; ++*next) {
    if (*next == 0) continue;
    const auto q0 = T.project(centroid(r.herd[*next - 1])), q1 = T.project(centroid(r.herd[*next]));
    trail->segment(q0[0], q0[1], q1[0], q1[1], 2.0, render_colors::kSheepPath);
  }
}

//! Frame at time t over the background and trail: replans, herders, sheep, offset point, the progress bar.
void draw_frame(const Prepared& p, double t, Raster* img) {
  namespace col = render_colors;
  const RunView& r = p.run;
  const PanelTransform& T = p.plan.panel;
  for (const auto& e : r.replans)
    if (e.t <= t) {
      const auto q = T.project(e.position);
      img->segment(q[0] - 5, q[1], q[0] + 5, q[1], 2.0, col::kRoute);
      img->segment(q[0], q[1] - 5, q[0], q[1] + 5, 2.0, col::kRoute);
    }
  for (const auto& h : at_time(r.t, r.herders, t)) {
    const auto q = T.project(h);
    img->disc(q[0], q[1], std::max(3.5, r.herder_body * T.scale), col::kHerders);
  }
  for (const auto& s : at_time(r.t, r.herd, t)) {
    const auto q = T.project(s);
    img->disc(q[0], q[1], std::max(4.0, r.herd_body * T.scale), col::kHerd);
  }
  if (r.offset_point.size() == r.t.size()) {
    std::vector<std::vector<P>> op;
    for (const auto& o : r.offset_point) op.push_back({o});
    const auto q = T.project(at_time(r.t, op, t)[0]);
    img->disc(q[0], q[1], 2.5, col::kOffset);
  }
  const VideoPlan& v = p.plan;
  const int y = v.height - kBar;
  img->rect(0, y, v.width, kBar, col::kGrid);
  img->rect(0, y, static_cast<int>(std::lround(v.width * (t - v.t0) / (v.t1 - v.t0))), kBar, col::kInk);
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

//! A private folder for ffmpeg's output, made by mkdtemp (mode 0700, a fresh name: nobody else can plant a file
//! or a link in it), removed with its content when it goes out of scope.
class TempDir {
 public:
  TempDir() {
    std::error_code ec;
    fs::path base = fs::temp_directory_path(ec);
    if (ec) base = "/tmp";
    std::string tmpl = (base / "herd-video-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw EnvironmentError(tmpl, std::string("cannot create a private folder: ") + std::strerror(errno));
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::string ffmpeg_command(const VideoPlan& v, bool gif, const std::string& out) {
  std::ostringstream c;
  c << "ffmpeg -hide_banner -loglevel error -nostdin -y -f rawvideo -pix_fmt rgb24 -s " << v.width << "x" << v.height
    << " -framerate " << v.fps << " -i - ";
  if (gif) c << "-vf 'split[a][b];[a]palettegen=max_colors=32:stats_mode=diff[p];[b][p]paletteuse=dither=none' -loop 0 -f gif ";
  else c << "-c:v libx264 -preset veryfast -crf 23 -pix_fmt yuv420p -movflags +faststart -f mp4 ";
  c << shell_quote(out);
  return c.str();
}

//! Returns false when `cancel` stopped it.
bool encode(const Prepared& p, bool gif, const std::string& tmp, const std::atomic<bool>* cancel,
            void (*progress)(std::size_t, std::size_t)) {
  if (std::system("command -v ffmpeg >/dev/null 2>&1") != 0)
    throw EnvironmentError("ffmpeg", "not found on PATH (install Debian's ffmpeg: scripts/deps.sh)");
  const VideoPlan& v = p.plan;
  struct sigaction ignore {}, old {};
  ignore.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &ignore, &old);
  FILE* pipe = popen(ffmpeg_command(v, gif, tmp).c_str(), "w");
  if (!pipe) {
    sigaction(SIGPIPE, &old, nullptr);
    throw EnvironmentError("ffmpeg", std::strerror(errno));
  }
  Raster trail = background(p);
  std::size_t next = 0;
  bool ok = true;
  const auto cancelled = [cancel] { return cancel && cancel->load(); };
  for (std::size_t k = 0; k < v.frames && ok && !cancelled(); ++k) {
    const double t = v.t0 + static_cast<double>(k) * v.speedup / v.fps;
    extend_trail(p, t, &trail, &next);
    Raster img = trail;
    draw_frame(p, t, &img);
    ok = std::fwrite(img.rgb.data(), 1, img.rgb.size(), pipe) == img.rgb.size();
    if (progress) progress(k + 1, v.frames);
  }
  const int status = pclose(pipe);
  sigaction(SIGPIPE, &old, nullptr);
  if (cancelled()) return false;  // ffmpeg may have had the same Ctrl-C: its status does not matter
  if (!ok || status != 0) throw EnvironmentError("ffmpeg", "encoding failed (exit status " + std::to_string(status) + ")");
  return true;
}

}  // namespace

VideoPlan plan_video(const mission::Result& result, const std::string& source, const VideoOptions& options) {
  return prepare(result, source, options).plan;
}

VideoPlan write_video_file(const mission::Result& result, const std::string& source, const std::string& output,
                           VideoOptions options, void (*progress)(std::size_t, std::size_t)) {
  std::string ext = fs::path(output).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  options.gif = ext == ".gif";
  if (!options.gif && ext != ".mp4" && output != "-")
    throw InputError(output, "", "the video's extension must be .mp4 or .gif");
  Prepared p = prepare(result, source, options);
  const TempDir dir;
  const std::string tmp = dir.path() + (options.gif ? "/video.gif" : "/video.mp4");
  if (!encode(p, options.gif, tmp, options.cancel, progress)) {
    p.plan.cancelled = true;
    return p.plan;
  }
  std::ifstream in(tmp, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  if (!in && !in.eof()) throw EnvironmentError(tmp, "cannot read the encoded video back");
  mission::write_atomic(output, bytes.str());
  return p.plan;
}

}  // namespace herd::render
