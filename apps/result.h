// Result JSON (herd.result/1, INTERFACE.md): the resolved scenario, the plan and the simulation.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

#include "apps/scenario.h"
#include "control/simulation.h"

namespace herd::app {

//! Clearance figures from a collision monitor (absent in free space).
struct CollisionSummary {
  int herd_collisions{0};                 //!< steps with a sheep touching an obstacle
  int herder_collisions{0};               //!< steps with a herder body touching an obstacle
  std::optional<double> herd_clearance;   //!< smallest sheep-body clearance [m]
  std::optional<double> herder_clearance; //!< smallest herder-body clearance [m]
};

//! The "simulation" object of the result.
nlohmann::json simulation_json(const Scenario& scenario, const control::Outcome& outcome,
                               const CollisionSummary& collisions = {});
//! The "plan" object for runs that do not plan (status skipped) with the route the simulation followed.
nlohmann::json skipped_plan_json(const Scenario& scenario, const std::string& reason);
//! Assembles {"schema", "scenario", "plan", "simulation"?, "warnings"}.
nlohmann::json result_json(const Scenario& scenario, const nlohmann::json& plan,
                           const std::optional<nlohmann::json>& simulation);
//! Serialises deterministically (sorted keys, fixed indentation, newline at the end).
std::string dump_result(const nlohmann::json& result);
//! Rounds to 1e-6 (micrometres, microseconds) so that sampled trajectories stay compact.
double round6(double v);
//! A position as a JSON array of `dim` numbers, rounded with round6.
nlohmann::json position_json(const control::Vec3& p, int dim);

}  // namespace herd::app
