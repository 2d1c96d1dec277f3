#include "apps/common.h"

#include <signal.h>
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

namespace {
std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted.store(true); }
}  // namespace

const std::atomic<bool>* interrupt_flag() { return &g_interrupted; }

void install_interrupt_handler() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  // A closed terminal (SIGHUP) stops like Ctrl-C, unless the caller ignores it on purpose (nohup): then it stays
  // ignored and the work goes on.
  struct sigaction hup {};
  if (::sigaction(SIGHUP, nullptr, &hup) == 0 && hup.sa_handler != SIG_IGN) ::sigaction(SIGHUP, &sa, nullptr);
}

void refuse_output_over_input(const std::string& output, const std::vector<std::string>& inputs,
                              const std::string& option) {
  if (output.empty() || output == "-" || output == "/dev/stdout") return;
  for (const auto& in : inputs) {
    std::error_code ec;
    if (fs::equivalent(output, in, ec) && !ec)
      throw InputError(output, option, "is the input file " + in + " (writing it would replace the " +
                                                     "input): choose another output path");
  }
}

int first_non_utf8_argument(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (!valid_utf8(argv[i])) return i;
  return 0;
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
