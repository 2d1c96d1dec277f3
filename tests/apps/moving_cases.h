// Randomised moving-obstacle crossings run as a batch (moving_obstacles_test.cc, moving_heavy_test.cc).
#pragma once

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "herd/mission/batch.h"
#include "herd/mission/io.h"

namespace herd::test {

//! The results lines of `trials` seeded trials of the scenario `file` with moving_random {time_shift [s],
//! speed_spread} and the given sweeps, run on 2 jobs; the scenario must be noise-free.
inline std::vector<nlohmann::json> randomised_crossings(const std::string& file, double time_shift, double speed_spread,
                                                        int trials, std::vector<mission::SweepAxis> sweeps) {
  mission::BatchSpec spec;
  spec.scenario = mission::read_scenario_file(file);
  spec.scenario["moving_random"] = {{"time_shift", time_shift}, {"speed_spread", speed_spread}};
  EXPECT_EQ(spec.scenario["herd"].value("noise", nlohmann::json::object()).value("motion", 0.0), 0.0) << file;
  spec.scenario_file = file;
  spec.trials = trials;
  spec.sweeps = std::move(sweeps);
  mission::MemorySink sink;
  mission::WorldCache worlds;
  mission::BatchControl control;
  control.jobs = 2;
  mission::run_batch(spec, sink, worlds, control);
  return sink.lines;
}

}  // namespace herd::test
