// Files in and out: whole-file reads with errors naming the file, and atomic writes of results.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>

#include "herd/core/error.h"

namespace herd::mission {

//! Largest input file read_text_file accepts (scenario, result, results file): 256 MiB, so that a device or a
//! hostile file cannot make herd read (and parse) without bound.
constexpr std::size_t kMaxInputBytes = std::size_t{1} << 28;

//! Largest scenario or experiment file: 32 MiB (a scenario of 100,000 sheep and 100,000 waypoints is about 10 MB),
//! so that reading one stays under 1 GB of memory (nlohmann-json holds 8 to 16 times the text).
constexpr std::size_t kMaxScenarioBytes = std::size_t{1} << 25;

//! Reads a whole file (at most `max_bytes`). Throws InputError naming it when it is missing, a directory
//! (`expected` says what was wanted), unreadable (with the OS error) or larger than the cap.
std::string read_text_file(const std::string& path, const std::string& expected,
                           std::size_t max_bytes = kMaxInputBytes);

//! Deepest nesting of arrays and objects a JSON input may have. herd's own files nest at most ~12 deep; the cap
//! keeps every later walk of a document (copies, comparisons, dump) from deep recursion.
constexpr std::size_t kMaxJsonDepth = 100;

//! The nesting depth of JSON text: the most '[' and '{' open at once outside strings (a linear scan; a malformed
//! text is left to the parser). `line` (if given) is set to the 1-based line where that depth is first exceeded
//! past `limit`; the scan stops there.
std::size_t json_depth(const std::string& text, std::size_t limit = kMaxJsonDepth, std::size_t* line = nullptr);

//! Parses JSON text of `source` (a file, "FILE:LINE", an option). Throws InputError naming it when the text is
//! nested deeper than kMaxJsonDepth ("nested N deep at line L, the limit is 100") or malformed.
nlohmann::json parse_json_text(const std::string& text, const std::string& source);

//! True when `s` is well-formed UTF-8 (no overlong forms, surrogates or code points above U+10FFFF). JSON text,
//! and so every file herd writes, is UTF-8: command-line values that are not are refused at input.
bool valid_utf8(const std::string& s);

//! Reads a JSON file; throws InputError naming the file (and line/column) when unreadable, nested deeper than
//! kMaxJsonDepth or malformed.
nlohmann::json read_json_file(const std::string& path, std::size_t max_bytes = kMaxInputBytes);

//! A scenario or experiment file: read_json_file with the kMaxScenarioBytes cap.
nlohmann::json read_scenario_file(const std::string& path);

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
