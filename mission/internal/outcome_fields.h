// The figures of a run's outcome (control::Outcome) in a result's "simulation" section (docs/results.md), listed
// once: mission/result.cc writes them from this list and mission/result_read.cc reads them back from it, so a
// figure added here is both written and read.
#pragma once

#include <cstddef>

#include "herd/control/simulation.h"
#include "herd/mission/scenario.h"

namespace herd::mission::outcome_fields {
using control::Outcome;

//! A distance [m] or time [s]: written round6 (a non-finite value is null), read as NaN when null.
struct Number {
  const char* key;
  double Outcome::*member;
};
inline constexpr Number kNumbers[] = {
    {"final_goal_distance", &Outcome::final_goal_distance},
    {"final_offset_distance", &Outcome::final_offset_distance},
    {"min_offset_distance", &Outcome::min_offset_distance},
    {"simulated_time", &Outcome::time},
    {"min_herder_separation", &Outcome::min_herder_separation},
    {"max_spread", &Outcome::max_spread},
};

//! When a count is written (older results stay byte-identical: a count added later is written only where it
//! applies). It is read whenever present.
enum class When { kAlways, kSlidingWalls, kVehicles, kStrombom };

//! A count, at simulation.KEY or simulation.PARENT.KEY.
struct Count {
  const char* parent;  //!< nullptr: at the top of the section
  const char* key;
  std::size_t Outcome::*member;
  When when;
};
inline constexpr Count kCounts[] = {
    {nullptr, "steps", &Outcome::steps, When::kAlways},
    {nullptr, "wall_corrections", &Outcome::wall_corrections, When::kSlidingWalls},
    {nullptr, "safety_interventions", &Outcome::safety_interventions, When::kVehicles},
    {"collisions", "herder_herder", &Outcome::herder_contacts, When::kAlways},  // docs/closed_loop.md
    {"collisions", "herder_sheep", &Outcome::sheep_contacts, When::kAlways},
    {"strategy", "collect_steps", &Outcome::collect_steps, When::kStrombom},
    {"strategy", "drive_steps", &Outcome::drive_steps, When::kStrombom},
};

//! Whether a count with rule `w` is written for a run of `sc`.
inline bool written(When w, const Scenario& sc) {
  switch (w) {
    case When::kAlways: return true;
    case When::kSlidingWalls: return sc.model.herd.walls.response == control::WallResponse::kSlide;
    case When::kVehicles: return control::vehicle_features_on(sc.model.herders);  // docs/vehicles.md
    case When::kStrombom: return sc.model.controller.strategy == control::StrategyKind::kStrombom;
  }
  return false;
}

}  // namespace herd::mission::outcome_fields
