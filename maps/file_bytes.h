// Reading a whole map file into memory, with the errors a user can act on.
#pragma once

#include <string>

namespace herd::maps {

//! Largest map file read [bytes].
constexpr long long kMaxFileBytes = 1LL << 30;

//! The bytes of a regular file; throws MapError naming the path if it is missing, a directory, unreadable or empty.
std::string read_file_bytes(const std::string& path);

}  // namespace herd::maps
