// Loads the OMPL plugin (ompl_backend.h) with dlopen on first use. Where from, in order: $HERD_OMPL_PLUGIN (a
// file), the build tree's plugin (when it exists), the installed one (<libdir>/herd/).
#include <dlfcn.h>

#include <cstdlib>

#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <sys/stat.h>
#include <vector>

#include "planning/internal/ompl_backend.h"

namespace herd::planning::internal {
namespace {

bool exists(const std::string& path) {
  struct stat st {};
  return !path.empty() && ::stat(path.c_str(), &st) == 0;
}

std::vector<std::string> candidates() {
  if (const char* env = std::getenv("HERD_OMPL_PLUGIN"); env && *env) return {env};
  std::vector<std::string> out;
  for (const char* p : {HERD_OMPL_PLUGIN_BUILD, HERD_OMPL_PLUGIN_INSTALL})
    if (exists(p)) out.emplace_back(p);
  if (out.empty()) out.emplace_back(HERD_OMPL_PLUGIN_INSTALL);  // for the error message
  return out;
}

// Throws EnvironmentError (exit 3: the installation, not the input, is at fault) naming the files tried.
const OmplBackend* load() {
  std::string tried, files;
  for (const std::string& path : candidates()) {
    files += (files.empty() ? "" : ", ") + path;
    // RTLD_LOCAL: OMPL's symbols stay the plugin's; the handle is kept for the life of the process.
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* e = ::dlerror();
      tried += (tried.empty() ? "" : "; ") + std::string(e ? e : path.c_str());
      continue;
    }
    using Entry = const OmplBackend* (*)();
    auto entry = reinterpret_cast<Entry>(::dlsym(handle, "herd_ompl_backend"));
    if (entry) return entry();
    tried += (tried.empty() ? "" : "; ") + path + ": no symbol herd_ompl_backend";
  }
  throw EnvironmentError(files, "cannot load herd's OMPL planner plugin (" + tried +
                                    "); reinstall herd or set HERD_OMPL_PLUGIN to its libherd_ompl.so");
}

}  // namespace

const std::vector<std::string>& planner_names_list() {
  // The same names, in the same order, as the plugin's registry (tests/planning checks they agree).
  static const std::vector<std::string> names = {"RRTConnect", "RRT",      "RRTstar", "InformedRRTstar",
                                                 "SORRTstar",  "BITstar",  "ABITstar", "PRM",
                                                 "PRMstar",    "LazyPRMstar", "BiTRRT",   "HerdShortest"};
  return names;
}

const OmplBackend& ompl_backend() {
  static std::once_flag once;
  static const OmplBackend* backend = nullptr;
  static std::optional<EnvironmentError> error;
  std::call_once(once, [] {
    try {
      backend = load();
    } catch (const EnvironmentError& e) {
      error = e;
    }
  });
  if (!backend) throw *error;
  return *backend;
}

}  // namespace herd::planning::internal
