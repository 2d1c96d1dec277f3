// Comparisons of herder strategies and herd models (`herd compare`): strategies x herd models x scenarios x
// trials as resumable batches, summarised in one table (docs/strategies.md).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "herd/mission/batch.h"

namespace herd::mission {

//! An experiment file (docs/strategies.md): {"name", "trials", "scenarios": [paths relative to the file],
//! "strategies": {name: {dotted key: value, ...}}, "herd_models": {name: {...}}}; each strategy / model entry sets
//! controller.strategy / herd.model to its name plus its own overrides.
struct CompareSpec {
  nlohmann::json experiment;  //!< the experiment JSON
  std::string file;           //!< where it came from (scenario paths are relative to its folder)
  std::string dir;            //!< output folder: one JSONL per cell, compare.json, compare.md
  int trials{0};              //!< > 0: overrides the experiment's trial count
  Shard shard;                //!< `--shard I/N`: this process runs its share of every cell (docs/comparison.md)
};

//! Runs (or resumes) every cell and returns the table {"schema": "herd.compare/1", "rows": [...]}: per scenario,
//! strategy and herd model the success rate under goal.success = center and = all (with Wilson 95 % intervals),
//! failures by stage, median time to goal, mean herder distance, median largest spread, smallest clearance.
//! Throws InputError naming the experiment key for a bad experiment, before anything runs.
//! Sharded (shard.count > 1): runs this shard's trials of every cell into DIR/CELL.shard-I-of-N.jsonl and returns
//! {"schema": "herd.compare/1", "shard": "I/N", "rows": []}: a share has no table. Unsharded: first merges every
//! DIR/CELL.shard-*.jsonl into DIR/CELL.jsonl, runs what is still missing, and tabulates.
nlohmann::json run_compare(const CompareSpec& spec, WorldCache& worlds, const BatchControl& control = {});

//! The table as Markdown.
std::string compare_markdown(const nlohmann::json& table);

}  // namespace herd::mission
