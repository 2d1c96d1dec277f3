#include "herd/mission/results_file.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>

#include "herd/core/error.h"
#include "herd/core/printable.h"
#include "herd/mission/io.h"
#include "herd/mission/records.h"

namespace herd::mission {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kBatchSchema = "herd.batch/1";

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

// Appends all of `s` with as few write() calls as the kernel allows (one for any line of ordinary size). When a
// write fails (disk full, I/O error) the file is cut back to where it was, so it keeps whole lines only and a
// resumed batch finds every trial written so far; the error names the file and the OS error.
void write_all(int fd, const std::string& s, const std::string& path) {
  struct stat st {};
  const bool sized = ::fstat(fd, &st) == 0;
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t w = ::write(fd, s.data() + done, s.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const int err = w < 0 ? errno : EIO;
      if (sized && done > 0) (void)!::ftruncate(fd, st.st_size);
      throw EnvironmentError(path, std::string("write failed: ") + std::strerror(err));
    }
    done += static_cast<std::size_t>(w);
  }
}

std::string join(const std::vector<std::string>& v, const std::string& sep = ", ") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s.empty() ? "(none)" : s;
}

// Every header must describe the same scenario and the same swept keys.
void check_headers(const std::vector<json>& headers, const std::string& path, const std::string& fingerprint,
                   const std::vector<std::string>& sweep_keys, const std::string& what) {
  for (const auto& line : headers) {
    const BatchHeader h = batch_header_from_json(line, path);  // checked when read: cannot throw here
    const std::string& fp = h.fingerprint;
    if (fp != fingerprint)
      throw InputError(path, "fingerprint", "holds results of a different scenario (fingerprint " + fp + ", " + what + " " +
                       fingerprint + "); use another results file");
    const auto& keys = h.sweep_keys;
    if (keys != sweep_keys)
      throw InputError(path, "sweep_keys", "was written with sweep keys {" + join(keys) + "}, " + what + " sweeps {" +
                       join(sweep_keys) + "}; use another results file");
  }
}

// The lock a writing batch holds (JsonlFileSink::open: flock LOCK_EX), taken without waiting by a merge on each
// of its files (shared on inputs, exclusive on an existing output), so a merge never reads a file half written
// nor replaces one a batch still appends to. Released when it goes out of scope.
class MergeLock {
 public:
  MergeLock(const std::string& path, bool exclusive) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd_ < 0) return;  // missing or unreadable: the read that follows names it
    struct stat st {};
    if (::fstat(fd_, &st) == 0 && S_ISREG(st.st_mode) && ::flock(fd_, (exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) != 0)
      throw InputError(path, "", "a herd batch is writing this file; merge once it has ended");
  }
  ~MergeLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  MergeLock(const MergeLock&) = delete;
  MergeLock& operator=(const MergeLock&) = delete;

 private:
  int fd_{-1};
};

}  // namespace

void check_results_line(const json& j, const std::string& where) {
  // The keys and types of docs/batch.md "Typed records".
  if (j.contains("schema")) (void)batch_header_from_json(j, where);
  else (void)trial_record_from_json(j, where);
}

ResultsFile read_results(const std::string& path) {
  return parse_results(read_text_file(path, "a results file (.jsonl)"), path);
}

ResultsFile parse_results(const std::string& text, const std::string& path) {
  ResultsFile rf;
  std::size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    ++line_no;
    const auto nl = text.find('\n', pos);
    const bool complete = nl != std::string::npos;
    const std::string line = text.substr(pos, complete ? nl - pos : std::string::npos);
    const std::size_t end = complete ? nl + 1 : text.size();
    if (trim(line).empty()) {
      pos = end;
      if (complete) rf.valid_bytes = end;
      continue;
    }
    if (json_depth(line) > kMaxJsonDepth)
      throw InputError(path + ":" + std::to_string(line_no), "",
                       "JSON nested deeper than the limit of " + std::to_string(kMaxJsonDepth) + " levels");
    json j = json::parse(line, nullptr, false);
    const bool ok = !j.is_discarded() && j.is_object() &&
                    ((j.contains("schema") && j["schema"] == kBatchSchema) ||
                     j.contains("trial"));
    if (!ok) {
      if (!complete) {  // a line cut short by a killed run
        rf.partial_last_line = true;
        break;
      }
      throw InputError(path + ":" + std::to_string(line_no), "", "not a herd batch results line (" +
                       (j.is_discarded() ? std::string("malformed JSON") : std::string("no 'trial' or 'schema'")) + ")");
    }
    check_results_line(j, path + ":" + std::to_string(line_no));
    if (j.contains("schema")) rf.headers.push_back(std::move(j));
    else rf.trials.push_back(std::move(j));
    if (!complete) rf.missing_final_newline = true;
    rf.valid_bytes = end;
    pos = end;
  }
  return rf;
}

JsonlFileSink::JsonlFileSink(std::string path) : path_(std::move(path)) {}

JsonlFileSink::~JsonlFileSink() {
  if (fd_ >= 0) ::close(fd_);
}

std::set<std::string> JsonlFileSink::open(const json& header) {
  const BatchHeader ours = batch_header_from_json(header, path_);
  const std::string& fingerprint = ours.fingerprint;
  const std::vector<std::string>& sweep_keys = ours.sweep_keys;
  auto inspect = [&](ResultsFile* rf) {
    std::error_code ec;
    if (!fs::exists(path_, ec)) return;
    *rf = read_results(path_);
    check_headers(rf->headers, path_, fingerprint, sweep_keys, "this batch");
    if (rf->headers.empty() && !rf->trials.empty())
      throw InputError(path_, "schema", "has trial lines but no herd.batch/1 header; use another results file");
    // A last line cut short is repaired only in a file herd wrote (with its header): anything else is kept.
    if (rf->headers.empty() && rf->partial_last_line)
      throw InputError(path_, "schema", "is not a herd batch results file (no herd.batch/1 header; it would be cut): "
                       "use another results file");
  };
  // Batches append to their file and read it back to resume: a device or a FIFO cannot be either.
  struct stat target {};
  if (::stat(path_.c_str(), &target) == 0 && !S_ISREG(target.st_mode))
    throw InputError(path_, "", "a results file must be a regular file (batches append to it and resume from it)");
  ResultsFile existing;
  inspect(&existing);
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw EnvironmentError(path_, std::string("cannot open for appending: ") + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0)
    throw InputError(path_, "", "another herd batch is writing this file (give each shard its own file)");
  existing = ResultsFile{};
  inspect(&existing);  // again, now that we hold the lock
  struct stat st {};
  if (::fstat(fd_, &st) == 0 && static_cast<std::size_t>(st.st_size) > existing.valid_bytes) {
    repaired_ = static_cast<std::size_t>(st.st_size) - existing.valid_bytes;
    if (::ftruncate(fd_, static_cast<off_t>(existing.valid_bytes)) != 0)
      throw EnvironmentError(path_, std::string("cannot discard the partial last line: ") + std::strerror(errno));
  }
  if (existing.missing_final_newline) write_all(fd_, "\n", path_);
  if (existing.headers.empty()) write_all(fd_, header.dump() + "\n", path_);
  std::set<std::string> done;
  for (const auto& t : existing.trials) done.insert(trial_key(t));
  return done;
}

void JsonlFileSink::write(const json& line) { write_all(fd_, line.dump() + "\n", path_); }

void JsonlFileSink::close() {
  if (fd_ < 0) return;
  const int synced = ::fsync(fd_);
  const int err = errno;
  ::close(fd_);
  fd_ = -1;
  if (synced != 0 && err != EINVAL) throw EnvironmentError(path_, std::string("sync failed: ") + std::strerror(err));
}

std::size_t merge_results(const std::vector<std::string>& inputs, const std::string& output) {
  if (inputs.empty()) throw InputError("", "--merge", "give the results files to merge");
  std::optional<json> header;
  std::map<std::string, json> lines;  // sorted by key
  std::size_t conflicts = 0;
  std::vector<std::unique_ptr<MergeLock>> locks;
  locks.push_back(std::make_unique<MergeLock>(output, true));
  for (const auto& path : inputs) {
    locks.push_back(std::make_unique<MergeLock>(path, false));
    const ResultsFile rf = read_results(path);
    if (rf.partial_last_line) print_line("herd: warning: " + path + ": discarding a partial last line");
    if (rf.headers.empty() && !rf.trials.empty()) throw InputError(path, "schema", "has trial lines but no herd.batch/1 header");
    for (const auto& h : rf.headers) {
      if (!header) {
        header = h;
        continue;
      }
      const BatchHeader first = batch_header_from_json(*header, path);
      check_headers({h}, path, first.fingerprint, first.sweep_keys, "the first file has");
    }
    for (const auto& t : rf.trials) {
      const auto [it, inserted] = lines.emplace(trial_key(t), t);
      if (!inserted && it->second != t) ++conflicts;
    }
  }
  if (conflicts)
    print_line("herd: warning: " + std::to_string(conflicts) + " trial(s) appear with different contents (kept the first; " +
               "different herd versions or --timing?)");
  if (!header) throw InputError(inputs.front(), "schema", "no herd.batch/1 results in the given files");
  // Stable order: parameters (as JSON values), then trial index.
  std::vector<const json*> order;
  for (const auto& kv : lines) order.push_back(&kv.second);
  std::sort(order.begin(), order.end(), [](const json* a, const json* b) {
    const json pa = a->value("parameters", json::object()), pb = b->value("parameters", json::object());
    if (pa != pb) return pa < pb;
    return a->value("trial", 0LL) < b->value("trial", 0LL);
  });
  std::string text = header->dump() + "\n";
  for (const json* l : order) text += l->dump() + "\n";
  write_atomic(output, text);
  return order.size();
}

}  // namespace herd::mission
