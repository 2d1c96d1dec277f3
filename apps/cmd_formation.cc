// `herd formation`: the sizing tool: speed range and herder offsets for m herders on radius r.
#include <cmath>
#include <iostream>
#include <optional>
#include <sstream>

#include "apps/commands.h"
#include "apps/common.h"
#include "herd/mission/result.h"
#include "herd/control/formation.h"
#include "herd/control/speed_map.h"

namespace herd::app {

void add_formation_command(CLI::App& app, CommandRunner& runner) {
  struct Args {
    int dim{2};
    int herders{0};
    double radius{0.0};
    double speed{NAN};
    double gain{1.0};
    std::string branch{"full"};
    double spread_beta{3.14159265358979323846};
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("formation", "Speed range and herder offsets for M herders on radius R (heading +x)");
  cmd->add_option("--dim", a->dim, "Dimension, 2 or 3")->required();
  cmd->add_option("--herders", a->herders, "Number of herders m")->required();
  cmd->add_option("--radius", a->radius, "Control radius r [m]")->required();
  auto* speed = cmd->add_option("--speed", a->speed, "Desired herd speed [m/s] (default: the largest)");
  cmd->add_option("--gain", a->gain, "Repulsion gain G of the herd (default 1)");
  cmd->add_option("--branch", a->branch, "3-D inverse branch: full (default) or paper (0, 3 pi)");
  cmd->add_option("--spread-beta", a->spread_beta, "3-D polar spread Delta_beta [rad] (default pi)");
  cmd->callback([&runner, a, speed] {
    const bool speed_given = speed->count() > 0;
    runner = [a, speed_given] {
      if (speed_given && !std::isfinite(a->speed))
        throw InputError("herd formation", "--speed", "must be a finite number of m/s, got " + std::to_string(a->speed));
      for (const auto& [name, v] : {std::pair<const char*, double>{"--radius", a->radius}, {"--gain", a->gain},
                                    {"--spread-beta", a->spread_beta}})
        if (!std::isfinite(v)) throw InputError("herd formation", name, "must be a finite number, got " + std::to_string(v));
      if (a->branch != "full" && a->branch != "paper")
        throw InputError("herd formation", "--branch", "must be full or paper, got " + a->branch);
      const auto branch = a->branch == "paper" ? control::SpeedBranch::kPaper : control::SpeedBranch::kFullMonotone;
      control::FormationSizing f;
      try {
        f = control::size_formation(a->dim, a->herders, a->radius, a->gain,
                                    !speed_given ? std::nullopt : std::optional<double>(a->speed), branch,
                                    a->spread_beta);
      } catch (const control::ConfigError& e) {
        // Name the command-line option rather than the scenario key.
        std::string option = e.key();
        for (auto [from, to] : {std::pair<std::string, std::string>{"herders.count", "--herders"},
                                {"controller.radius", "--radius"}, {"herd.repulsion_gain", "--gain"},
                                {"dimension", "--dim"}, {"controller.spread_beta", "--spread-beta"},
                                {"speed", "--speed"}})
          if (option == from) option = to;
        throw InputError("herd formation", option, e.rule());
      }
      nlohmann::json off = nlohmann::json::array();
      for (const auto& o : f.offsets) {
        nlohmann::json p = nlohmann::json::array();
        for (int k = 0; k < a->dim; ++k) p.push_back(o[k]);
        off.push_back(p);
      }
      nlohmann::json out = {{"dimension", a->dim},
                            {"herders", a->herders},
                            {"radius", a->radius},
                            {"gain", a->gain},
                            {"speed_range", {f.min_speed, f.max_speed}},
                            {"speed", f.speed},
                            {"spread", f.spread},
                            {"spread_range", {0.0, f.branch_end}},
                            {"offsets", off}};
      if (a->dim == 3) out["spread_beta"] = f.spread_beta;
      write_atomic("-", out.dump(2) + "\n");
      return kOk;
    };
  });
}

}  // namespace herd::app
