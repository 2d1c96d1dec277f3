// Internal: what the animated page shows, as the JSON its script reads (docs/viewer.md), and the map images.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "render/map_layers.h"
#include "render/run_view.h"
#include "herd/render/view.h"

namespace herd::render::detail {

//! One map image of the page: a view's name and its PNG as a data: URI.
struct ViewImage {
  std::string name;
  std::string data_uri;
};

//! The page's data: frames (decimated), route, corridor, events, series, per-agent clearance, the map views
//! (their images returned apart in `images`, to sit in <img> elements) and 3-D voxels.
nlohmann::json view_data(const RunView& r, const MapData& map, const ViewOptions& opt, std::vector<ViewImage>* images);

//! Frames kept: at most opt.max_frames, fewer when agents x dimension x frames would exceed opt.max_numbers.
std::vector<std::size_t> view_frames(const RunView& r, const ViewOptions& opt);

}  // namespace herd::render::detail
