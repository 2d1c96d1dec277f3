// Collision worlds built from real map files: the one question planning and the closed loop ask.
// Public surface of herd::maps; no FCL, OctoMap or yaml-cpp type appears here.
#pragma once

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "herd/core/error.h"

namespace herd::maps {

struct Grid;

//! A map file that cannot be used: the message names the file, the key or offset, and the rule broken.
class MapError : public herd::Error {
 public:
  //! A bad map file: `file`, then the rule it breaks (with the offset or key inside the file, if any).
  MapError(std::string file, std::string rule) : herd::Error(Kind::kInput, std::move(file), "", std::move(rule)) {}
  //! A bad key of a map description (ROS YAML, primitives JSON).
  MapError(std::string file, std::string key, std::string rule)
      : herd::Error(Kind::kInput, std::move(file), std::move(key), std::move(rule)) {}
};

//! Receives herd::maps' warnings, one line each (e.g. a map_server key that map_server ignores).
using WarningSink = std::function<void(const std::string& line)>;
//! Replaces the sink (thread-safe) and returns the previous one; an empty sink (the default) prints
//! "herd: warning: LINE" on stderr.
WarningSink set_warning_sink(WarningSink sink);

//! How cells/voxels that were never observed count. Space outside the bounds is always an obstacle.
enum class UnknownPolicy { kObstacle, kFree };

//! Axis-aligned bounds [m]; 2-D worlds have min.z() == max.z() == 0.
struct Bounds {
  Eigen::Vector3d min{Eigen::Vector3d::Zero()};
  Eigen::Vector3d max{Eigen::Vector3d::Zero()};
};

//! The part of a grid map to load (cells overlapping the box [m]; z ignored in 2-D); space outside is obstacle.
struct MapRegion {
  std::optional<Bounds> bounds;    //!< always crop to this (scenario map.bounds, map convert --bounds)
  std::optional<Bounds> interest;  //!< crop to this only when the whole map exceeds the dense limit (kMaxVoxels)
};

struct LoadOptions {
  UnknownPolicy unknown{UnknownPolicy::kObstacle};  //!< policy for unknown cells/voxels
  MapRegion region{};                               //!< the part of a grid map to load (default: all of it)
};

//! Where World::load spent its time [s] (wall clock).
struct LoadTimes {
  double read{0.0};            //!< reading and decoding the file into a grid (or scene)
  double distance_field{0.0};  //!< the signed distance field (grid worlds; exact worlds have none)
};

//! An immutable collision world. Points are [x, y, z] in metres; 2-D worlds ignore z.
//! Thread-safe for concurrent const queries.
class World {
 public:
  virtual ~World() = default;

  //! Loads a ROS map_server YAML (+PGM), an OctoMap .bt/.ot or a primitives .json. Throws MapError.
  static std::unique_ptr<World> load(const std::string& path, const LoadOptions& options = {});

  virtual int dimension() const = 0;              //!< 2 or 3
  virtual double resolution() const = 0;          //!< cell/voxel edge [m]; 0 for exact primitives
  virtual Bounds bounds() const = 0;              //!< region inside which space may be free [m]

  //! Signed distance [m] from p to the nearest obstacle (occupied cell, unknown cell under kObstacle, or the
  //! bounds' edge); negative inside an obstacle. Fast path (distance field), exact within resolution().
  virtual double clearance(const Eigen::Vector3d& p) const = 0;
  //! Same quantity through exact geometry (FCL); slow, the ground truth.
  virtual double clearance_exact(const Eigen::Vector3d& p) const = 0;

  //! True if the disc (2-D) / ball (3-D) of radius [m] at p touches an obstacle (fast path).
  virtual bool collides(const Eigen::Vector3d& p, double radius) const { return clearance(p) < radius; }
  //! True if the disc/ball touches an obstacle, decided by FCL against the exact geometry.
  virtual bool collides_exact(const Eigen::Vector3d& p, double radius) const = 0;

  //! Occupancy raster (e.g. for rendering or conversion): grid worlds return their own grid (argument ignored);
  //! others are sampled at cell centres with the given cell edge [m] (<= 0: the world's default).
  //! Needs herd/maps/grid.h.
  virtual Grid to_grid(double resolution) const;

  //! Description for `herd map info`: dimension, resolution, bounds {min,max}, width/height for grids, counts.
  virtual nlohmann::json info() const = 0;

  //! The time World::load took, by part (zero for worlds made otherwise). The exact (FCL) geometry is not part of
  //! loading: grid worlds make it lazily, per region, at the first exact query there.
  LoadTimes load_times() const { return load_times_; }

 protected:
  LoadTimes load_times_;
};

}  // namespace herd::maps
