// Shared plumbing of the herd command: errors, atomic output, progress. Thin by design.
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include "herd/core/error.h"
#include "herd/core/printable.h"
#include "herd/mission/io.h"

namespace herd::app {

// The command line speaks the mission library's language: scenarios, results, errors, file I/O.
using namespace herd::mission;  // NOLINT: apps/ is the library's thin caller
using herd::EnvironmentError;
using herd::InputError;

//! Exit codes of every command (docs/cli.md).
enum ExitCode : int { kOk = 0, kMissionFailed = 1, kBadInput = 2, kEnvironment = 3, kInternal = 4, kInterrupted = 130 };

//! Set by SIGINT/SIGTERM once install_interrupt_handler() ran: long work stops cleanly and keeps what it did.
const std::atomic<bool>* interrupt_flag();
void install_interrupt_handler();

//! Refuses (InputError naming `option` and the file) an output that is one of the inputs (the same file, through
//! any path, link or hard link): writing it would replace the input. "-" and "" (stdout) are never an input.
void refuse_output_over_input(const std::string& output, const std::vector<std::string>& inputs,
                              const std::string& option = "-o");

//! The index of the first command-line argument that is not valid UTF-8, 0 when all are.
int first_non_utf8_argument(int argc, char** argv);

//! True when stderr is a terminal (progress is shown only then).
bool stderr_is_terminal();

//! A one-line progress indicator with ETA on stderr, silent when stderr is not a terminal.
class Progress {
 public:
  Progress(std::string label, double total);
  ~Progress();
  void update(double done);
  void finish();

 private:
  std::string label_;
  double total_;
  double start_;
  double last_print_{-1.0};
  bool enabled_;
  bool finished_{false};
};

}  // namespace herd::app
