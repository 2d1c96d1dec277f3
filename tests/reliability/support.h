// Helpers of the fault tests: temporary folders, small scenarios, running the herd binary (waited for, or spawned
// to be signalled), a FIFO reader, and whether this machine lets the test mount a tmpfs or drop root.
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace herd::reliability_test {

namespace fs = std::filesystem;

//! A fresh folder under the system temporary folder, removed (permissions restored first) at the end.
class TempDir {
 public:
  explicit TempDir(const std::string& name) {
    path_ = fs::temp_directory_path() / ("herd_rel_" + name + "_" + std::to_string(::getpid()));
    cleanup();
    fs::create_directories(path_);
  }
  ~TempDir() { cleanup(); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string path() const { return path_.string(); }

 private:
  void cleanup() {
    std::error_code ec;
    if (fs::exists(path_, ec))
      for (const auto& e : fs::recursive_directory_iterator(path_, ec))
        if (e.is_directory(ec)) fs::permissions(e.path(), fs::perms::owner_all, fs::perm_options::add, ec);
    fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path_, ec);
  }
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

inline std::string q(const std::string& s) { return "'" + s + "'"; }

inline int count_lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

//! The trial lines of a results file (header lines and a cut last line dropped), sorted.
inline std::vector<std::string> sorted_trial_lines(const std::string& path) {
  std::vector<std::string> out;
  const std::string text = read_file(path);
  std::size_t pos = 0;
  while (pos < text.size()) {
    const auto nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // a cut last line is not a trial
    const std::string l = text.substr(pos, nl - pos);
    if (!l.empty() && l.find("\"schema\":\"herd.batch/1\"") == std::string::npos) out.push_back(l);
    pos = nl + 1;
  }
  std::sort(out.begin(), out.end());
  return out;
}

//! A fast 2-D scenario (one sheep, four herders): about 1 ms per trial of 30 s.
inline std::string small_scenario(double duration = 30.0, int seed = 3) {
  return R"({"name": "small", "dimension": 2, "goal": {"position": [0.0, 0.0], "tolerance": 0.1},
  "herd": {"count": 1, "box": {"min": [-6.0, -6.0], "max": [6.0, 6.0]}},
  "herders": {"count": 4, "tracking_gain": 20.0, "spread": 6.0},
  "controller": {"gain": 0.1, "offset": 1.0, "radius": 1.0},
  "simulation": {"dt": 0.01, "duration": )" +
         std::to_string(duration) + R"(, "seed": )" + std::to_string(seed) + "}}";
}

//! 3-D, m = 7, 60 s trials that never stop early: a few ms each, so that signals land mid-batch.
inline std::string slow_scenario(int seed = 9) {
  return R"({"dimension": 3, "goal": {"position": [0, 0, 0]},
    "herd": {"count": 1, "box": {"min": [-8, -8, -8], "max": [8, 8, 8]}}, "herders": {"count": 7},
    "simulation": {"duration": 60.0, "seed": )" +
         std::to_string(seed) + R"(, "stop_at_goal": false}})";
}

struct CommandResult {
  int code{-1};
  std::string out, err;
};

inline int exit_code(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

//! Runs a shell command line (already quoted), capturing stdout and stderr into files of `dir`.
inline CommandResult run_shell(const std::string& cmd, const TempDir& dir, const std::string& tag = "cmd") {
  const std::string out = dir.file(tag + ".out"), err = dir.file(tag + ".err");
  const std::string full = "(" + cmd + ") >" + q(out) + " 2>" + q(err) + " </dev/null";
  CommandResult r;
  r.code = exit_code(std::system(full.c_str()));
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

//! Runs `herd ARGS` (ARGS already quoted).
inline CommandResult run_herd(const std::string& args, const TempDir& dir, const std::string& tag = "herd") {
  return run_shell(q(HERD_BIN) + " " + args, dir, tag);
}

//! `herd ARGS...` started in the background with stderr into `err_file`; signal it, then wait().
class Spawned {
 public:
  Spawned(std::vector<std::string> args, const std::string& err_file) {
    args.insert(args.begin(), HERD_BIN);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ok_ = posix_spawn(&pid_, HERD_BIN, &fa, nullptr, argv.data(), environ) == 0;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Spawned() {
    if (ok_ && !waited_) {
      ::kill(pid_, SIGKILL);
      wait();
    }
  }
  bool ok() const { return ok_; }
  void signal(int sig) const { ::kill(pid_, sig); }
  int wait() {
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    waited_ = true;
    return exit_code(status);
  }
  //! True once the process ended (without reaping it twice).
  bool finished() {
    if (waited_) return true;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      waited_ = true;
      code_ = exit_code(status);
      return true;
    }
    return false;
  }
  int code() const { return code_; }

 private:
  pid_t pid_{0};
  bool ok_{false};
  bool waited_{false};
  int code_{-1};
};

//! Waits until `path` holds at least `n` trial lines (or `seconds` passed); returns how many it holds.
inline std::size_t wait_for_lines(const std::string& path, std::size_t n, double seconds = 30.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  std::size_t have = 0;
  while ((have = sorted_trial_lines(path).size()) < n && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  return have;
}

//! Reads a FIFO to its end on a thread. finish() unblocks a reader whose writer never came, then joins.
class FifoReader {
 public:
  explicit FifoReader(std::string path, std::size_t stop_after = 0) : path_(std::move(path)) {
    thread_ = std::thread([this, stop_after] {
      const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
      opened_ = true;
      if (fd < 0) return;
      char buf[65536];
      while (true) {
        const ssize_t n = ::read(fd, buf, sizeof buf);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        data_.append(buf, static_cast<std::size_t>(n));
        if (stop_after && data_.size() >= stop_after) break;  // a reader that goes away early
      }
      ::close(fd);
    });
  }
  ~FifoReader() { finish(); }
  //! The bytes read.
  const std::string& finish() {
    if (thread_.joinable()) {
      if (!opened_) {  // nobody opened the FIFO for writing: pair with the blocked reader and close
        const int fd = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
        if (fd >= 0) ::close(fd);
      }
      thread_.join();
    }
    return data_;
  }

 private:
  std::string path_;
  std::atomic<bool> opened_{false};
  std::string data_;
  std::thread thread_;
};

//! True when this process may mount a tmpfs in a private mount namespace (`unshare -m`): root in a privileged
//! container or on a machine, not in an unprivileged container.
inline bool can_mount_tmpfs() {
  static const bool ok = std::system("unshare --mount --propagation private sh -c "
                                     "'d=$(mktemp -d) && mount -t tmpfs -o size=64k tmpfs \"$d\" && umount \"$d\"; "
                                     "r=$?; rmdir \"$d\"; exit $r' >/dev/null 2>&1") == 0;
  return ok;
}

//! The command prefix that runs a program without the power to ignore file permissions: `setpriv` to nobody when
//! we are root, nothing otherwise; "" with *ok = false when root cannot drop its rights here.
inline std::string unprivileged_prefix(bool* ok) {
  *ok = true;
  if (::geteuid() != 0) return "";
  const std::string prefix = "setpriv --reuid=65534 --regid=65534 --clear-groups ";
  *ok = std::system((prefix + "test -x " + q(HERD_BIN) + " >/dev/null 2>&1").c_str()) == 0;
  return prefix;
}

}  // namespace herd::reliability_test
