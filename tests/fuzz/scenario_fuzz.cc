// libFuzzer entry point: the scenario JSON reader (parse_scenario) refuses bad input with herd::Error only, and
// what it accepts serialises (to_json) into a scenario that it accepts again. Any other exception is a finding.
#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <cstdlib>

#include "herd/core/error.h"
#include "herd/mission/io.h"
#include "herd/mission/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  nlohmann::json j;  // through the readers' parse: its depth limit (deep seeds) and errors
  try {
    j = herd::mission::parse_json_text(std::string(reinterpret_cast<const char*>(data), size), "fuzz/scenario.json");
  } catch (const herd::Error&) {
    return 0;
  }
  herd::mission::Scenario sc;
  try {
    sc = herd::mission::parse_scenario(j, "fuzz/scenario.json");
  } catch (const herd::Error&) {
    return 0;
  }
  try {
    (void)herd::mission::parse_scenario(herd::mission::to_json(sc), "fuzz/scenario.json");
  } catch (const herd::Error&) {
    std::abort();  // the resolved scenario must read back
  }
  return 0;
}
