// libFuzzer entry point: the validating OctoMap reader (.bt and .ot) must never crash or over-allocate.
#include <cstddef>
#include <cstdint>
#include <string>

#include "herd/maps/octomap_file.h"
#include "herd/maps/world.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    herd::maps::decode_octomap(std::string(reinterpret_cast<const char*>(data), size), "fuzz.bt");
  } catch (const herd::maps::MapError&) {
  }
  return 0;
}
