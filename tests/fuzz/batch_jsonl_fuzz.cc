// libFuzzer entry point: a batch results file met on resume. The input becomes the file; JsonlFileSink::open
// (read back, check the headers, cut a partial last line, collect the finished trials) and merge_results refuse
// bad files with herd::Error only. Any other exception is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "herd/core/error.h"
#include "herd/mission/results_file.h"

namespace {
const std::string& scratch() {
  static const std::string path = [] {
    const char* tmp = std::getenv("TMPDIR");
    return std::string(tmp ? tmp : "/tmp") + "/herd_fuzz_batch_" + std::to_string(::getpid()) + ".jsonl";
  }();
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const herd::mission::ResultsFile rf = herd::mission::parse_results(text, "fuzz.jsonl");
    for (const auto& t : rf.trials) (void)herd::mission::trial_key(t);
  } catch (const herd::Error&) {
  }
  const std::string& path = scratch();
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  }
  try {
    herd::mission::JsonlFileSink sink(path);
    const nlohmann::json header = {{"schema", "herd.batch/1"},
                                   {"fingerprint", "fnv1a64:0123456789abcdef"},
                                   {"scenario_file", "fuzz.json"},
                                   {"scenario", nlohmann::json::object()},
                                   {"sweep_keys", nlohmann::json::array()}};
    (void)sink.open(header);
    sink.close();
  } catch (const herd::Error&) {
  }
  try {
    (void)herd::mission::merge_results({path}, path + ".merged");
  } catch (const herd::Error&) {
  }
  std::remove(path.c_str());
  std::remove((path + ".merged").c_str());
  return 0;
}
