// libFuzzer entry point: the map_server YAML reader must refuse or accept every input without crashing.
#include <cstddef>
#include <cstdint>
#include <string>

#include "herd/maps/ros_map.h"
#include "herd/maps/world.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    herd::maps::parse_ros_map_yaml(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
  } catch (const herd::maps::MapError&) {
  }
  return 0;
}
