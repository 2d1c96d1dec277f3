// libFuzzer entry point: the result reader (result_from_json, used by `herd render`) refuses bad input with
// herd::Error only; what it accepts serialises again (to_json) and renders without a map.
#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

#include "herd/core/error.h"
#include "herd/mission/io.h"
#include "herd/mission/result.h"
#include "herd/render/render.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  nlohmann::json j;  // through the readers' parse: its depth limit (deep seeds) and errors
  try {
    j = herd::mission::parse_json_text(std::string(reinterpret_cast<const char*>(data), size), "fuzz/result.json");
  } catch (const herd::Error&) {
    return 0;
  }
  try {
    const herd::mission::Result r = herd::mission::result_from_json(j, "fuzz/result.json");
    (void)herd::mission::dump_result(herd::mission::to_json(r));
    herd::render::RenderOptions opt;
    opt.map_clearance = false;
    opt.max_points = 200;
    (void)herd::render::render_result_svg(r, opt);
  } catch (const herd::Error&) {
  }
  return 0;
}
