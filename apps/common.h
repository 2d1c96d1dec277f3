// Shared plumbing of the herd command: errors, atomic output, progress. Thin by design.
#pragma once

#include <nlohmann/json.hpp>

#include <stdexcept>
#include <string>

namespace herd::app {

//! Bad input or usage (exit code 2). The message names the file, the key and the rule.
class InputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

//! Exit codes of every command (INTERFACE.md).
enum ExitCode : int { kOk = 0, kMissionFailed = 1, kBadInput = 2, kInternal = 3 };

//! Writes content to path atomically (temporary file in the same folder, then rename); "-" or "" = stdout.
void write_atomic(const std::string& path, const std::string& content);

//! Reads a whole file; throws InputError naming it when it is a directory (`expected` says what was wanted) or
//! cannot be opened.
std::string read_text_file(const std::string& path, const std::string& expected);

//! Reads a JSON file; throws InputError naming the file (and line/column) when unreadable or malformed.
nlohmann::json read_json_file(const std::string& path);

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
