// Batch results files (JSONL, docs/batch.md): the file sink with resume and repair, reading back, merging.
#pragma once

#include <nlohmann/json.hpp>

#include <set>
#include <string>
#include <vector>

#include "herd/mission/batch.h"

namespace herd::mission {

//! A results file read back: header lines ("schema": "herd.batch/1") and trial lines, in file order.
struct ResultsFile {
  std::vector<nlohmann::json> headers;
  std::vector<nlohmann::json> trials;
  std::size_t valid_bytes{0};       //!< length of the well-formed prefix (whole lines)
  bool partial_last_line{false};    //!< the file ended in a line cut short (a killed run)
  bool missing_final_newline{false};//!< the last line is complete JSON but lacks its newline
};

//! The keys herd reads from a results-file line, typed: a header's fingerprint and scenario_file strings, scenario
//! an object, sweep_keys strings; a trial line as trial_record_from_json reads it (herd/mission/records.h: trial
//! and status required, every key of TrialRecord typed). Throws InputError naming `where` ("FILE:LINE") and the key.
void check_results_line(const nlohmann::json& line, const std::string& where);

//! Reads a results file. A malformed last line without its newline is reported as partial (not an error);
//! any other malformed line is an InputError naming the file and line.
ResultsFile read_results(const std::string& path);
//! The same on the text of a results file; `path` names it in errors.
ResultsFile parse_results(const std::string& text, const std::string& path);

//! Appends trial lines to a JSONL file, resuming it: open() refuses a file of another scenario or other sweep
//! keys, takes an exclusive lock (one writer per file), cuts a partial last line left by a killed run and
//! writes the header when the file has none. Each line is one write(); close() syncs the file.
class JsonlFileSink : public ResultSink {
 public:
  explicit JsonlFileSink(std::string path);
  ~JsonlFileSink() override;
  JsonlFileSink(const JsonlFileSink&) = delete;
  JsonlFileSink& operator=(const JsonlFileSink&) = delete;

  std::set<std::string> open(const nlohmann::json& header) override;
  void write(const nlohmann::json& line) override;
  void close() override;
  std::size_t repaired() const { return repaired_; }  //!< bytes of a partial last line discarded by open()

 private:
  std::string path_;
  int fd_{-1};
  std::size_t repaired_{0};
};

//! Merges results files (shards, reruns) into `output`: one header, each trial once, sorted by key.
//! Refuses (InputError) files of different scenarios. Returns the number of trial lines written.
std::size_t merge_results(const std::vector<std::string>& inputs, const std::string& output);

}  // namespace herd::mission
