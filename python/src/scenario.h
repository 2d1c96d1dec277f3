// herd.Scenario: the source JSON (kept, so that overrides, batches and pickles round-trip) and its parse.
#pragma once

#include "common.h"

#include "herd/mission/scenario.h"

namespace herd::py_bind {

struct PyScenario {
  nlohmann::json source;                            //!< the scenario JSON as given
  std::string file;                                 //!< where it came from (relative map paths resolve there)
  std::shared_ptr<const mission::Scenario> parsed;  //!< resolved and validated

  static PyScenario make(nlohmann::json source, std::string file);
};

}  // namespace herd::py_bind
