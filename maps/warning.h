// Internal to herd::maps (not installed): sending one warning line to the sink set by set_warning_sink (world.h).
#pragma once

#include <string>

namespace herd::maps {

//! Sends one warning line (no "herd: warning: " prefix, no newline) to the current sink.
void warn(const std::string& line);

}  // namespace herd::maps
