// Internal: the map of a result picture. Finding the map file, loading it, rasterising it and projecting 3-D
// voxels onto the panels' planes, and writing each cell state as one merged SVG path.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "herd/maps/grid.h"
#include "herd/maps/world.h"
#include "herd/render/render.h"
#include "render/run_view.h"

namespace herd::render::detail {

//! Cell states of a projected layer: 0 free, 1 occupied, 2 unknown.
struct Layer {
  int nu{0}, nv{0};
  double res{0.0};
  double origin_u{0.0}, origin_v{0.0};  //!< lower corner of cell (0, 0) [m]
  std::vector<std::uint8_t> cells;      //!< index u + nu * v, v = 0 at the bottom
  std::size_t occupied{0}, unknown{0};
};

//! Slabs of a 3-D picture: [0] the z range projected onto the top view, [1] the y range onto the side view [m].
using Slabs = std::array<std::array<double, 2>, 2>;

//! The map as drawn.
struct MapData {
  bool loaded{false};
  std::string path;
  int dim{2};
  P bmin{}, bmax{};
  std::vector<Layer> layers;  //!< one per panel: [map] in 2-D, [top, side] in 3-D
  Slabs slabs{};              //!< 3-D: the slabs projected
  std::unique_ptr<maps::World> world;
};

//! The map file of the run: map_file itself if absolute, else the first that exists of: next to scenario_file,
//! scenario_file's folder taken relative to result_file's folder, result_file's folder, the working folder.
//! "" if none; `tried` lists the candidates (normalised).
std::string resolve_map_path(const RunView& r, const std::string& result_file, std::vector<std::string>* tried);

//! Slabs the run occupies (3-D, unless full_projection): widened by the footprint, so that floors and ceilings
//! do not hide the walls. Unbounded in 2-D.
Slabs run_slabs(const RunView& r, const RenderOptions& opt);

//! Loads and rasterises the map (--map or the scenario's). Throws InputError when --map cannot be used; the
//! scenario's map that cannot be found, loaded or rasterised is one line to `warn` ("drawn without obstacles")
//! and comes back not loaded (free space).
MapData load_map(const RunView& r, const std::string& result_file, const RenderOptions& opt, const Slabs& slabs,
                 const maps::WarningSink& warn);

//! Projects a grid onto axes (u, v); 3-D: only voxels whose centre lies in `slab` of the collapsed axis.
Layer project_grid(const maps::Grid& g, int axis_u, int axis_v, const std::array<double, 2>& slab);

//! Cells of one state merged into rectangles (identical runs of consecutive rows join), as one path in cell units.
std::string layer_path(const Layer& L, std::uint8_t state);

}  // namespace herd::render::detail
