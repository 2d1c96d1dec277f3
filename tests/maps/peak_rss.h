// Runs a command and reports its exit status and peak resident memory (wait4's ru_maxrss), for the heavy tests.
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <string>
#include <vector>

extern char** environ;

namespace herd::maps::test {

struct Measured {
  int code{-1};          //!< exit status, or 128 + signal
  double peak_mib{0.0};  //!< peak resident set [MiB]
};

//! Runs argv[0] with the arguments, stdout and stderr to the given files.
inline Measured run_measured(const std::vector<std::string>& argv, const std::string& out, const std::string& err) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  Measured m;
  if (posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ) != 0) return m;
  posix_spawn_file_actions_destroy(&fa);
  int status = 0;
  rusage ru{};
  if (wait4(pid, &status, 0, &ru) != pid) return m;
  m.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  m.peak_mib = static_cast<double>(ru.ru_maxrss) / 1024.0;
  return m;
}

}  // namespace herd::maps::test
