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
void add_map_command(CLI::App& app, CommandRunner& runner);

}  // namespace herd::app
