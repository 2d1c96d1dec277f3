// The `herd` command: parses the command line, dispatches, and turns every error into an exit code.
#include <iostream>

#include "apps/commands.h"
#include "apps/common.h"

int main(int argc, char** argv) {
  using namespace herd::app;
  CLI::App app{"herd: robotic herding with planned routes (Pierson & Schwager, T-RO 2018)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "herd 0.1.0");
  CommandRunner runner;
  add_simulate_command(app, runner);
  add_formation_command(app, runner);
  add_summary_command(app, runner);
#ifdef HERD_HAVE_MAP_COMMAND
  add_map_command(app, runner);
#endif
#ifdef HERD_HAVE_PLAN_COMMAND
  add_plan_command(app, runner);
#endif
#ifdef HERD_HAVE_RUN_COMMAND
  add_run_command(app, runner);
#endif
#ifdef HERD_HAVE_BENCH_PLAN_COMMAND
  add_bench_plan_command(app, runner);
#endif
#ifdef HERD_HAVE_BATCH_COMMAND
  add_batch_command(app, runner);
#endif
#ifdef HERD_HAVE_SUMMARIZE_COMMAND
  add_summarize_command(app, runner);
#endif
#ifdef HERD_HAVE_RENDER_COMMAND
  add_render_command(app, runner);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kOk : kBadInput;
  }
  try {
    return runner ? runner() : kBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "herd: error: " << e.what() << "\n";
    return kBadInput;
  } catch (const nlohmann::json::exception& e) {
    std::cerr << "herd: error: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "herd: error: out of memory\n";
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "herd: internal error: " << e.what() << "\n";
    return kInternal;
  }
}
