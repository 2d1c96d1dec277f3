#include "herd/mission/io.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace herd::mission {
namespace fs = std::filesystem;

namespace {

std::string os_error(int err) { return std::strerror(err); }

// SIGPIPE blocked in this thread while writing in place, so that a reader that went away (a FIFO, a pipe on
// stdout) is an EPIPE error reported like any other, not the death of the process. A SIGPIPE raised by our own
// write is consumed before the old mask comes back; one already pending stays pending.
class SigpipeGuard {
 public:
  SigpipeGuard() {
    sigset_t pipe;
    sigemptyset(&pipe);
    sigaddset(&pipe, SIGPIPE);
    sigset_t pending;
    sigpending(&pending);
    was_pending_ = sigismember(&pending, SIGPIPE) == 1;
    pthread_sigmask(SIG_BLOCK, &pipe, &old_);
  }
  ~SigpipeGuard() {
    if (got_epipe_ && !was_pending_) {
      sigset_t pipe;
      sigemptyset(&pipe);
      sigaddset(&pipe, SIGPIPE);
      const timespec zero{0, 0};
      while (sigtimedwait(&pipe, nullptr, &zero) < 0 && errno == EINTR) {
      }
    }
    pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  }
  void saw_epipe() { got_epipe_ = true; }
  SigpipeGuard(const SigpipeGuard&) = delete;
  SigpipeGuard& operator=(const SigpipeGuard&) = delete;

 private:
  sigset_t old_{};
  bool was_pending_{false};
  bool got_epipe_{false};
};

// Writes all of `content` to `fd`; returns 0 or the errno of the failing write().
int write_fd(int fd, const std::string& content, SigpipeGuard* guard) {
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t w = ::write(fd, content.data() + done, content.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      if (err == EPIPE && guard) guard->saw_epipe();
      return err;
    }
    if (w == 0) return EIO;
    done += static_cast<std::size_t>(w);
  }
  return 0;
}

// Where an output path leads: the path to open and how to write it.
struct Target {
  enum class Mode { kStdout, kInPlace, kAtomic } mode{Mode::kAtomic};
  std::string path;      // the file to write (for a symlink, the file it finally points to)
  bool exists{false};    // kAtomic: a regular file is already there (its permissions are kept)
  mode_t perm{0666};     // kAtomic: permissions of the file replaced
};

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// Follows symbolic links (not only the last: every link on the way to the file), so that a link stays a link and
// its target is replaced. /proc and /dev/fd are written in place: their links name open files, not paths.
Target resolve_output(const std::string& path) {
  if (path.empty() || path == "-" || path == "/dev/stdout") return {Target::Mode::kStdout, "stdout"};
  std::string p = path;
  for (int hops = 0; hops < 40; ++hops) {
    if (starts_with(p, "/proc/") || starts_with(p, "/dev/fd/")) return {Target::Mode::kInPlace, p};
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0) {
      const int err = errno;
      if (err == ENOENT) return {Target::Mode::kAtomic, p};  // a new file (its folder is checked when created)
      if (err == ENOTDIR) throw InputError(path, "", "a folder on the path is not a folder (a regular file?)");
      throw EnvironmentError(path, "cannot inspect " + (p == path ? std::string("the path") : p) + ": " + os_error(err));
    }
    if (S_ISLNK(st.st_mode)) {
      std::string link(static_cast<std::size_t>(st.st_size > 0 ? st.st_size : 255) + 1, '\0');
      const ssize_t n = ::readlink(p.c_str(), link.data(), link.size());
      if (n < 0) throw EnvironmentError(path, "cannot read the symbolic link " + p + ": " + os_error(errno));
      link.resize(static_cast<std::size_t>(n));
      const fs::path next(link);
      p = next.is_absolute() ? link : (fs::path(p).parent_path() / next).string();
      continue;
    }
    if (S_ISDIR(st.st_mode)) throw InputError(path, "", "output path is a directory");
    if (S_ISREG(st.st_mode)) {
      Target t{Target::Mode::kAtomic, p};
      t.exists = true;
      t.perm = st.st_mode & 07777;
      return t;
    }
    return {Target::Mode::kInPlace, p};  // character or block device, FIFO, socket: never replaced
  }
  throw EnvironmentError(path, os_error(ELOOP));
}

// " (-> TARGET)" when a symlink led elsewhere, for messages.
std::string via(const std::string& path, const Target& t) { return t.path == path ? "" : " (-> " + t.path + ")"; }

void write_stdout(const std::string& content) {
  std::cout.flush();  // whatever the program printed before comes first
  if (!std::cout) throw EnvironmentError("stdout", "write failed");
  SigpipeGuard guard;
  if (const int err = write_fd(STDOUT_FILENO, content, &guard))
    throw EnvironmentError("stdout", "write failed: " + os_error(err));
}

void write_in_place(const std::string& path, const Target& t, const std::string& content) {
  SigpipeGuard guard;
  int fd;
  do {
    fd = ::open(t.path.c_str(), O_WRONLY | O_TRUNC | O_NOCTTY | O_CLOEXEC);  // a FIFO waits for its reader
  } while (fd < 0 && errno == EINTR);
  if (fd < 0) throw EnvironmentError(path, "cannot open for writing" + via(path, t) + ": " + os_error(errno));
  int err = write_fd(fd, content, &guard);
  struct stat st {};
  if (!err && ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && ::fsync(fd) != 0 && errno != EINVAL) err = errno;
  if (::close(fd) != 0 && !err && errno != EINTR) err = errno;
  if (err) throw EnvironmentError(path, "write failed" + via(path, t) + ": " + os_error(err));
}

void write_replacing(const std::string& path, const Target& t, const std::string& content) {
  const fs::path target(t.path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    if (t.path == path) throw InputError(path, "", "output folder " + dir.string() + " does not exist");
    throw InputError(path, "", "the symbolic link points into a folder that does not exist: " + dir.string());
  }
  static std::atomic<unsigned> counter{0};
  // The temporary name stays within NAME_MAX (255 bytes) whatever the output's name: at most 200 bytes of it
  // (cut at a character boundary), then ".tmp.PID.N".
  std::string stem = target.filename().string();
  if (stem.size() > 200) {
    std::size_t cut = 200;
    while (cut > 0 && (static_cast<unsigned char>(stem[cut]) & 0xC0) == 0x80) --cut;
    stem.resize(cut);
  }
  const fs::path tmp = dir / ("." + stem + ".tmp." + std::to_string(::getpid()) + "." +
                              std::to_string(counter.fetch_add(1)));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOCTTY | O_CLOEXEC, t.exists ? 0600 : 0666);
  if (fd < 0)
    throw EnvironmentError(path, "cannot create a file in " + dir.string() + via(path, t) + ": " + os_error(errno));
  int err = write_fd(fd, content, nullptr);
  if (!err && t.exists && ::fchmod(fd, t.perm) != 0) err = errno;
  if (!err && ::fsync(fd) != 0 && errno != EINVAL) err = errno;
  if (::close(fd) != 0 && !err && errno != EINTR) err = errno;
  if (!err && ::rename(tmp.c_str(), t.path.c_str()) != 0) err = errno;
  if (err) {
    ::unlink(tmp.c_str());
    throw EnvironmentError(path, "write failed" + via(path, t) + ": " + os_error(err));
  }
  // The rename itself survives a crash once the folder is synced (best effort: some file systems refuse).
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace

std::string read_text_file(const std::string& path, const std::string& expected, std::size_t max_bytes) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path, "", "is a directory, expected " + expected);
  if (!fs::exists(path, ec)) throw InputError(path, "", "no such file (expected " + expected + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", std::string("cannot open file: ") + std::strerror(errno));
  // Read in pieces up to the cap: a device or FIFO without end (/dev/zero) is refused, not read forever.
  std::string text;
  std::string chunk(1 << 16, '\0');
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    text.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes)
      throw InputError(path, "", "file exceeds the limit of " + std::to_string(max_bytes) + " bytes");
  }
  if (in.bad()) throw InputError(path, "", std::string("read failed: ") + std::strerror(errno));
  return text;
}

bool valid_utf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    const std::size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (n == 0 || i + n > s.size() || (n == 2 && c < 0xC2)) return false;
    std::uint32_t cp = n == 1 ? c : c & (0x7F >> n);
    for (std::size_t k = 1; k < n; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    if ((n == 3 && (cp < 0x800 || (cp >= 0xD800 && cp <= 0xDFFF))) || (n == 4 && (cp < 0x10000 || cp > 0x10FFFF)))
      return false;
    i += n;
  }
  return true;
}

std::size_t json_depth(const std::string& text, std::size_t limit, std::size_t* line) {
  std::size_t depth = 0, deepest = 0, no = 1;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (c == '\n') ++no;
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') deepest = std::max(deepest, ++depth);
    else if ((c == ']' || c == '}') && depth > 0) --depth;
    if (deepest > limit) {
      if (line) *line = no;
      break;
    }
  }
  return deepest;
}

nlohmann::json parse_json_text(const std::string& text, const std::string& source) {
  std::size_t line = 0;
  if (json_depth(text, kMaxJsonDepth, &line) > kMaxJsonDepth)
    throw InputError(source, "", "JSON nested deeper than the limit of " + std::to_string(kMaxJsonDepth) +
                                     " levels (at line " + std::to_string(line) + ")");
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source, "", "malformed JSON (" + std::string(e.what()) + ")");
  }
}

nlohmann::json read_json_file(const std::string& path, std::size_t max_bytes) {
  return parse_json_text(read_text_file(path, "a JSON file", max_bytes), path);
}

nlohmann::json read_scenario_file(const std::string& path) {
  return parse_json_text(read_text_file(path, "a scenario or experiment JSON", kMaxScenarioBytes), path);
}

void write_atomic(const std::string& path, const std::string& content) {
  const Target t = resolve_output(path);
  switch (t.mode) {
    case Target::Mode::kStdout: return write_stdout(content);
    case Target::Mode::kInPlace: return write_in_place(path, t, content);
    case Target::Mode::kAtomic: return write_replacing(path, t, content);
  }
}

}  // namespace herd::mission
