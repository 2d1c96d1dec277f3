// Files in and out: whole-file reads with errors naming the file, and atomic writes of results.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>

#include "herd/control/error.h"

namespace herd::mission {

//! Largest input file read_text_file accepts (scenario, result, results file): 256 MiB, so that a device or a
//! hostile file cannot make herd read (and parse) without bound.
constexpr std::size_t kMaxInputBytes = std::size_t{1} << 28;

//! Reads a whole file (at most kMaxInputBytes). Throws InputError naming it when it is missing, a directory
//! (`expected` says what was wanted), unreadable (with the OS error) or larger than the cap.
std::string read_text_file(const std::string& path, const std::string& expected);

//! Reads a JSON file; throws InputError naming the file (and line/column) when unreadable or malformed.
nlohmann::json read_json_file(const std::string& path);

//! Writes an output. A regular file (or a new one) is replaced atomically: a temporary file in the same folder,
//! written, synced, then renamed over it (its permissions are kept), so a reader sees the old or the new content,
//! never a mix. A symbolic link is followed and its final target replaced that way (the link stays a link).
//! Character and block devices, FIFOs, sockets, /proc and /dev/fd paths are written in place, never replaced
//! (a FIFO waits for its reader). "", "-" and "/dev/stdout" are stdout. Every write, sync and close is checked.
//! Throws InputError when the path is a directory or its folder does not exist (usage), EnvironmentError naming
//! the file and the OS error when writing fails (disk full, permission, read-only file system, device error, a
//! reader that went away: EPIPE, never SIGPIPE). A failed replacement leaves the old file and no temporary file.
void write_atomic(const std::string& path, const std::string& content);

}  // namespace herd::mission
