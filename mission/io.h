// Files in and out: whole-file reads with errors naming the file, and atomic writes of results.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "herd/control/error.h"

namespace herd::mission {

//! Reads a whole file. Throws InputError naming it when it is missing, a directory (`expected` says what was
//! wanted) or unreadable (with the OS error).
std::string read_text_file(const std::string& path, const std::string& expected);

//! Reads a JSON file; throws InputError naming the file (and line/column) when unreadable or malformed.
nlohmann::json read_json_file(const std::string& path);

//! Writes `content` to `path` atomically (temporary file in the same folder, then rename); "-" or "" = stdout.
//! Throws InputError when the path is a directory or its folder does not exist (usage), EnvironmentError naming
//! the file and the OS error when writing fails (disk full, permission, device error). Nothing is left behind.
void write_atomic(const std::string& path, const std::string& content);

}  // namespace herd::mission
