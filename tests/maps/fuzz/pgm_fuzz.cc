// libFuzzer entry point: the PGM parser must refuse or accept every input without crashing.
#include <cstddef>
#include <cstdint>
#include <string>

#include "herd/maps/pgm.h"
#include "herd/maps/world.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const herd::maps::PgmImage img = herd::maps::decode_pgm(std::string(reinterpret_cast<const char*>(data), size), "fuzz.pgm");
    (void)herd::maps::encode_pgm(img);
  } catch (const herd::maps::MapError&) {
  }
  return 0;
}
