// Internal: batch lines (one JSON object per trial, herd batch) read into trials, grouped by parameter setting.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace herd::render::detail {

//! One trial line.
struct Trial {
  std::string group;          //!< parameters as "k=v, k=v"
  nlohmann::json params;      //!< the parameters object
  bool success{false};        //!< status reached_goal
  std::optional<double> time_to_goal;
  std::vector<double> t, od;  //!< ||p||(t) when kept
};

//! The trials of one parameter setting.
struct Group {
  std::string label;
  nlohmann::json params;
  std::size_t n{0}, ok{0};
  std::vector<double> ttg;  //!< times to goal of the successes
};

//! A batch: its trials, groups and the series of the success chart.
struct BatchData {
  std::vector<Trial> trials;
  std::vector<std::string> keys;              //!< swept keys in order of first appearance
  std::vector<Group> groups;                  //!< in order of first appearance
  std::map<std::string, std::size_t> group_index;  //!< label -> index into groups
  std::vector<std::size_t> order;             //!< groups sorted by parameter values
  std::vector<std::size_t> rank;              //!< rank[g]: position of group g in order
  // Success chart: x axis the first swept key, one series per setting of the others.
  std::string xkey;
  std::vector<nlohmann::json> xvals;          //!< distinct values of xkey, sorted
  bool numeric{false};                        //!< every x value is a number (and there are several)
  std::vector<std::string> series_of;         //!< series label of each group
  std::vector<std::string> series_labels;     //!< distinct series labels, in group order
  bool any_curves{false};                     //!< some trial has ||p||(t) samples

  std::size_t series_index(std::size_t g) const;
  //! The parameter `key` of group g (null when absent).
  nlohmann::json param(std::size_t g, const std::string& key) const;
};

//! One JSON object per non-blank line of a results file. A last line cut short (a batch killed half way, no
//! newline at the end) is skipped and its number returned in `partial` (when given); any other malformed line
//! throws InputError naming `path` and the line.
//! `line_numbers` (if given) receives the 1-based line of each JSON value returned.
std::vector<nlohmann::json> parse_lines(const std::string& text, const std::string& path, std::size_t* partial = nullptr,
                                        std::vector<std::size_t>* line_numbers = nullptr);

//! Reads the lines (header lines skipped); throws InputError naming `source`, the line and the key.
BatchData read_batch(const std::vector<nlohmann::json>& lines, const std::string& source);

//! A parameter value as text (numbers with at most 6 decimals).
std::string value_text(const nlohmann::json& v);

}  // namespace herd::render::detail
