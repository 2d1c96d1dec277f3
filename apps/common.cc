#include "apps/common.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

namespace herd::app {
namespace fs = std::filesystem;

namespace {
double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

void write_atomic(const std::string& path, const std::string& content) {
  if (path.empty() || path == "-") {
    std::cout << content;
    std::cout.flush();
    return;
  }
  const fs::path target(path);
  if (fs::is_directory(target)) throw InputError(path + ": output path is a directory");
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) throw InputError(path + ": output folder " + dir.string() + " does not exist");
  const fs::path tmp = dir / ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot write in folder " + dir.string());
    out << content;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw InputError(path + ": write failed (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path + ": cannot replace file: " + ec.message());
  }
}

std::string read_text_file(const std::string& path, const std::string& expected) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a directory, expected " + expected);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json read_json_file(const std::string& path) {
  const std::string text = read_text_file(path, "a JSON file");
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": malformed JSON (" + std::string(e.what()) + ")");
  }
}

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

Progress::Progress(std::string label, double total)
    : label_(std::move(label)), total_(total), start_(now_seconds()), enabled_(stderr_is_terminal()) {}

Progress::~Progress() { finish(); }

void Progress::update(double done) {
  if (!enabled_ || finished_) return;
  const double t = now_seconds();
  if (last_print_ >= 0.0 && t - last_print_ < 0.1) return;
  last_print_ = t;
  const double frac = total_ > 0 ? std::min(1.0, done / total_) : 0.0;
  const double elapsed = t - start_;
  const double eta = frac > 1e-9 ? elapsed * (1.0 - frac) / frac : 0.0;
  const int width = 30;
  const int filled = static_cast<int>(frac * width);
  std::fprintf(stderr, "\r%s [%.*s%*s] %5.1f%%  elapsed %.1fs  eta %.1fs ", label_.c_str(), filled,
               "##############################", width - filled, "", 100.0 * frac, elapsed, eta);
  std::fflush(stderr);
}

void Progress::finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  if (last_print_ >= 0.0) std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
}

}  // namespace herd::app
