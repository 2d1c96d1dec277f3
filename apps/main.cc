// The `herd` command: parses the command line, dispatches, and turns every error into an exit code.
#include <cstdlib>
#include <iostream>
#include <new>
#include <sstream>
#include <string>

#include "apps/commands.h"
#include "apps/common.h"

namespace {

// Out of memory is exit 3, never an abort: a reserve taken at start (address space only, never touched) is
// released when an allocation first fails, and that allocation throws std::bad_alloc. The unwinding that follows
// frees what was built, and destructors that allocate (nlohmann-json frees a document through a heap stack) find
// room in the reserve instead of terminating the process.
constexpr std::size_t kOutOfMemoryReserve = std::size_t{64} << 20;
void* g_reserve = nullptr;

void on_out_of_memory() {
  std::free(g_reserve);
  g_reserve = nullptr;
  std::set_new_handler(nullptr);
  throw std::bad_alloc();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace herd::app;
  g_reserve = std::malloc(kOutOfMemoryReserve);
  std::set_new_handler(on_out_of_memory);
  CLI::App app{"herd: robotic herding with planned routes (Pierson & Schwager, T-RO 2018)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "herd " HERD_VERSION);
  CommandRunner runner;
  add_simulate_command(app, runner);
  add_formation_command(app, runner);
  add_summary_command(app, runner);
  add_map_command(app, runner);
  add_plan_command(app, runner);
  add_run_command(app, runner);
  add_bench_plan_command(app, runner);
  add_batch_command(app, runner);
  add_summarize_command(app, runner);
  add_compare_command(app, runner);
  add_render_command(app, runner);
  add_view_command(app, runner);
  // Hidden, for tests/errors: breaks an internal invariant on purpose (exit 4, one line).
  app.add_subcommand("_demand", "")->group("")->callback([&runner] {
    runner = [] {
      const bool invariant_holds = false;
      HERD_DEMAND(invariant_holds);
      return kOk;
    };
  });
  if (const int bad = first_non_utf8_argument(argc, argv)) {
    herd::print_line("herd: error: argument " + std::to_string(bad) + " ('" + std::string(argv[bad]) +
                     "') is not valid UTF-8: herd records paths and values in JSON, which must be UTF-8");
    return kBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11's message may quote the argument (an unknown option): each of its lines through print_line.
    std::ostringstream err;
    const int code = app.exit(e, std::cout, err);
    std::istringstream lines(err.str());
    for (std::string line; std::getline(lines, line);) herd::print_line(line);
    return code == 0 ? kOk : kBadInput;
  }
  try {
    return runner ? runner() : kBadInput;
  } catch (const herd::Error& e) {
    if (e.kind() == herd::Error::Kind::kInternal) {
      herd::print_line(std::string("herd: internal error: ") + e.what());  // the rule says "a bug; please report it"
      return kInternal;
    }
    herd::print_line(std::string("herd: error: ") + e.what());
    return e.kind() == herd::Error::Kind::kEnvironment ? kEnvironment : kBadInput;
  } catch (const std::bad_alloc&) {
    herd::print_line("herd: error: out of memory");
    return kEnvironment;
  } catch (const std::exception& e) {
    herd::print_line(std::string("herd: internal error (a bug; please report it): ") + e.what());
    return kInternal;
  } catch (...) {
    herd::print_line("herd: internal error (a bug; please report it): unknown exception");
    return kInternal;
  }
}
