#include "herd/mission/io.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace herd::mission {
namespace fs = std::filesystem;

namespace {

// Writes all of `content` to a new file `tmp`; returns 0 or the errno of the failing call.
int write_new_file(const fs::path& tmp, const std::string& content) {
  std::FILE* f = std::fopen(tmp.c_str(), "wbx");
  if (!f) return errno;
  const bool wrote = std::fwrite(content.data(), 1, content.size(), f) == content.size() && std::fflush(f) == 0;
  const int err = wrote ? 0 : (errno ? errno : EIO);
  const bool synced = ::fsync(::fileno(f)) == 0 || errno == EINVAL;
  const int sync_err = synced ? 0 : errno;
  const bool closed = std::fclose(f) == 0;
  if (err) return err;
  if (sync_err) return sync_err;
  return closed ? 0 : (errno ? errno : EIO);
}

}  // namespace

std::string read_text_file(const std::string& path, const std::string& expected) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path, "", "is a directory, expected " + expected);
  if (!fs::exists(path, ec)) throw InputError(path, "", "no such file (expected " + expected + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", std::string("cannot open file: ") + std::strerror(errno));
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, "", std::string("read failed: ") + std::strerror(errno));
  return ss.str();
}

nlohmann::json read_json_file(const std::string& path) {
  const std::string text = read_text_file(path, "a JSON file");
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, "", "malformed JSON (" + std::string(e.what()) + ")");
  }
}

void write_atomic(const std::string& path, const std::string& content) {
  if (path.empty() || path == "-") {
    std::cout << content;
    std::cout.flush();
    if (!std::cout) throw EnvironmentError("stdout", "write failed");
    return;
  }
  const fs::path target(path);
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw InputError(path, "", "output path is a directory");
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) throw InputError(path, "", "output folder " + dir.string() + " does not exist");
  const fs::path tmp = dir / ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()));
  fs::remove(tmp, ec);
  if (const int err = write_new_file(tmp, content)) {
    fs::remove(tmp, ec);
    throw EnvironmentError(path, std::strerror(err));
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw EnvironmentError(path, "cannot replace the file: " + ec.message());
  }
}

}  // namespace herd::mission
