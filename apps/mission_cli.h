// What `herd run`, `herd simulate` and `herd plan` share: load, call run_mission, write, exit code.
#pragma once

#include <string>

#include "apps/common.h"
#include "herd/mission/run.h"

namespace herd::app {

//! Loads the scenario, runs run_mission with `options` (progress on a terminal, Ctrl-C cancels), writes the
//! result JSON to `output` atomically and returns the exit code: 0 success, 1 the mission failed (one line on
//! stderr saying where), 130 interrupted (the partial result is written).
int run_mission_command(const std::string& scenario_file, const std::string& output, RunOptions options,
                        const char* label);

}  // namespace herd::app
