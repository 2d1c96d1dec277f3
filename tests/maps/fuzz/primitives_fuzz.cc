// libFuzzer entry point: the primitives JSON reader must refuse or accept every input without crashing.
#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

#include "herd/maps/primitives.h"
#include "herd/maps/world.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  try {
    herd::maps::parse_scene(j, "fuzz.json");
  } catch (const herd::maps::MapError&) {
  }
  return 0;
}
