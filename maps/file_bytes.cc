#include "maps/file_bytes.h"

#include <filesystem>
#include <fstream>
#include <iterator>

#include "herd/maps/world.h"

namespace herd::maps {
namespace fs = std::filesystem;

std::string read_file_bytes(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw MapError(path, "file not found");
  if (fs::is_directory(st)) throw MapError(path, "is a directory, expected a map file");
  if (!fs::is_regular_file(st)) throw MapError(path, "not a regular file");
  const auto size = fs::file_size(path, ec);
  if (ec) throw MapError(path, "cannot read file size: " + ec.message());
  if (size == 0) throw MapError(path, "file is empty");
  if (static_cast<long long>(size) > kMaxFileBytes)
    throw MapError(path, "file of " + std::to_string(size) + " bytes exceeds the limit of " +
                   std::to_string(kMaxFileBytes) + " bytes");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MapError(path, "cannot open file");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) throw MapError(path, "read error");
  return bytes;
}

}  // namespace herd::maps
