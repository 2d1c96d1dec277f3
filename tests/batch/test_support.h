// Helpers of the batch tests: temporary folders, small scenarios, running the herd binary.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace herd::app::test {

namespace fs = std::filesystem;

//! A fresh folder under the system temporary folder, removed at the end of the test.
class TempDir {
 public:
  explicit TempDir(const std::string& name) {
    path_ = fs::temp_directory_path() / ("herd_batch_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

inline void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

//! Lines of a file, without the newlines.
inline std::vector<std::string> lines_of(const std::string& path) {
  std::vector<std::string> out;
  std::stringstream ss(read_file(path));
  std::string l;
  while (std::getline(ss, l))
    if (!l.empty()) out.push_back(l);
  return out;
}

//! The trial lines of a results file (header lines dropped), sorted.
inline std::vector<std::string> sorted_trial_lines(const std::string& path) {
  std::vector<std::string> out;
  for (const auto& l : lines_of(path))
    if (l.find("\"schema\":\"herd.batch/1\"") == std::string::npos) out.push_back(l);
  std::sort(out.begin(), out.end());
  return out;
}

//! A fast 2-D scenario (one sheep, four herders, 30 s): about 1 ms per trial.
inline std::string small_scenario(double duration = 30.0, int seed = 3) {
  return R"({"name": "small", "dimension": 2, "goal": {"position": [0.0, 0.0], "tolerance": 0.1},
  "herd": {"count": 1, "box": {"min": [-6.0, -6.0], "max": [6.0, 6.0]},
           "noise": {"motion": 0.0, "distribution": "uniform01"}},
  "herders": {"count": 4, "tracking_gain": 20.0, "spread": 6.0},
  "controller": {"gain": 0.1, "offset": 1.0, "radius": 1.0},
  "simulation": {"dt": 0.01, "duration": )" +
         std::to_string(duration) + R"(, "seed": )" + std::to_string(seed) + "}}";
}

struct CommandResult {
  int code{-1};
  std::string err;
};

//! Runs `herd ARGS` (ARGS already shell-quoted), capturing stderr.
inline CommandResult run_herd(const std::string& args, const std::string& err_file) {
  const std::string cmd = std::string("'") + HERD_BIN + "' " + args + " 2> '" + err_file + "'";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  r.err = read_file(err_file);
  return r;
}

}  // namespace herd::app::test
