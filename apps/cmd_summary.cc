// `herd summary RESULT.json`: three lines a person reads after a run.
#include <cstdio>
#include <iostream>
#include <sstream>

#include "apps/commands.h"
#include "apps/common.h"

namespace herd::app {

namespace {
const nlohmann::json& at(const nlohmann::json& j, const std::string& key, const std::string& file) {
  if (!j.is_object() || !j.contains(key)) throw InputError(file, key, "is required in a result");
  return j.at(key);
}
//! j[key], or null when j is not an object holding it (const operator[] must not meet a missing key).
nlohmann::json field(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) ? j.at(key) : nlohmann::json();
}
std::string num(const nlohmann::json& v, int prec = 2) {
  if (!v.is_number()) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v.get<double>());
  return buf;
}
}  // namespace

void add_summary_command(CLI::App& app, CommandRunner& runner) {
  auto file = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("summary", "Print a three-line summary of a result JSON");
  cmd->add_option("result", *file, "Result JSON written by run/plan/simulate")->required();
  cmd->callback([&runner, file] {
    runner = [file] {
      const nlohmann::json r = read_json_file(*file);
      if (!r.is_object() || !r.contains("schema") || r["schema"] != "herd.result/1")
        throw InputError(*file, "schema", "must be \"herd.result/1\"");
      std::ostringstream os;
      try {  // a key of another type than herd writes: named, exit 2
        const auto& sc = at(r, "scenario", *file);
        const auto& plan = at(r, "plan", *file);
        os << "scenario " << sc.value("name", "?") << ": " << sc.value("dimension", 0) << "-D, "
           << sc.at("herd").at("positions").size() << " sheep, " << sc.at("herders").value("count", 0)
           << " herders, control radius " << num(sc.at("controller").at("radius")) << " m\n";
        os << "plan: " << plan.value("status", "?");
        if (plan.contains("length")) os << ", length " << num(plan["length"]) << " m";
        if (plan.contains("footprint_radius")) os << ", footprint " << num(plan["footprint_radius"]) << " m";
        if (plan.contains("min_clearance")) os << ", min clearance " << num(plan["min_clearance"]) << " m";
        if (plan.contains("planning_time")) os << ", " << num(plan["planning_time"], 3) << " s";
        if (plan.contains("reason")) os << " (" << plan["reason"].get<std::string>() << ")";
        os << "\n";
        if (r.contains("simulation")) {
          const auto& s = r.at("simulation");
          os << "simulation: " << s.value("status", "?") << ", time to goal " << num(field(s, "time_to_goal"), 1)
             << " s, final goal distance " << num(field(s, "final_goal_distance")) << " m, collisions herd "
             << field(s, "collisions").value("herd", 0) << " / herders " << field(s, "collisions").value("herders", 0);
          if (s.contains("reason")) os << " (" << s["reason"].get<std::string>() << ")";
          os << "\n";
        } else {
          os << "simulation: none\n";
        }
      } catch (const nlohmann::json::exception& e) {
        throw InputError(*file, "", std::string("not a herd result: ") + e.what());
      }
      write_atomic("-", os.str());  // checked: /dev/full is exit 3
      return kOk;
    };
  });
}

}  // namespace herd::app
