// Runs the herd binary in tests: exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace herd::test {

struct CliResult {
  int code{-1};
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::string temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("herd_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir.string();
}

//! Runs `herd ARGS` through the shell; the code is the exit status, or 128 + signal.
inline CliResult run_herd(const std::string& args, const std::string& tag = "run") {
  const std::string dir = temp_dir("cli");
  const std::string out = dir + "/" + tag + ".out", err = dir + "/" + tag + ".err";
  const std::string cmd = std::string("'") + HERD_BIN + "' " + args + " >'" + out + "' 2>'" + err + "' </dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r;
  if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status)) r.code = 128 + WTERMSIG(status);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

inline std::string write_file(const std::string& name, const std::string& content) {
  const std::string path = temp_dir("files") + "/" + name;
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

inline int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace herd::test
