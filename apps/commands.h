// Each `herd` subcommand registers itself on the CLI11 app; the callback returns the exit code.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace herd::app {

using CommandRunner = std::function<int()>;

//! Registers a subcommand; `runner` is set to its action when the subcommand is chosen.
void add_simulate_command(CLI::App& app, CommandRunner& runner);
void add_formation_command(CLI::App& app, CommandRunner& runner);
void add_summary_command(CLI::App& app, CommandRunner& runner);
void add_map_command(CLI::App& app, CommandRunner& runner);        // apps/cmd_map.cc (maps)
void add_plan_command(CLI::App& app, CommandRunner& runner);       // apps/cmd_plan.cc (planning)
void add_run_command(CLI::App& app, CommandRunner& runner);        // apps/cmd_run.cc (closed loop on maps)
void add_bench_plan_command(CLI::App& app, CommandRunner& runner); // apps/cmd_bench_plan.cc
void add_batch_command(CLI::App& app, CommandRunner& runner);      // apps/cmd_batch.cc
void add_summarize_command(CLI::App& app, CommandRunner& runner);  // apps/cmd_summarize.cc
void add_compare_command(CLI::App& app, CommandRunner& runner);    // apps/cmd_compare.cc
void add_render_command(CLI::App& app, CommandRunner& runner);     // apps/cmd_render.cc
void add_view_command(CLI::App& app, CommandRunner& runner);       // apps/cmd_view.cc

}  // namespace herd::app
