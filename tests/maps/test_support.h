// Helpers shared by the maps tests: inline ASCII grids, brute-force distances, temporary folders.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

#include "herd/maps/grid.h"

namespace herd::maps::test {

//! A 2-D grid drawn in ASCII, first string = top row: '#' occupied, '.' free, '?' unknown.
Grid ascii_grid(const std::vector<std::string>& rows, double resolution, const Eigen::Vector3d& origin);

//! Distance [m] from p to the nearest blocking cell (occupied, or unknown if `unknown_blocks`) or to the outside of
//! the grid, by looping over every cell; negative (minus the distance to the nearest open cell) when p is blocked.
double brute_force_clearance(const Grid& grid, const Eigen::Vector3d& p, bool unknown_blocks = true);

//! A fresh empty folder under the system's temporary directory, removed when the test program ends.
std::filesystem::path temp_dir(const std::string& tag);

//! Writes bytes to a file.
void write_file(const std::filesystem::path& path, const std::string& bytes);
//! Reads a whole file.
std::string read_file(const std::filesystem::path& path);

}  // namespace herd::maps::test
