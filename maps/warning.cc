#include "maps/warning.h"

#include <iostream>
#include <mutex>

#include "herd/core/printable.h"
#include "herd/maps/world.h"

namespace herd::maps {
namespace {

std::mutex& sink_mutex() {
  static std::mutex m;
  return m;
}

WarningSink& sink() {
  static WarningSink s;
  return s;
}

}  // namespace

WarningSink set_warning_sink(WarningSink s) {
  const std::lock_guard<std::mutex> lock(sink_mutex());
  std::swap(sink(), s);
  return s;
}

void warn(const std::string& line) {
  const std::lock_guard<std::mutex> lock(sink_mutex());
  if (sink()) {
    sink()(line);
  } else {
    print_line("herd: warning: " + line);
  }
}

}  // namespace herd::maps
