#pragma once
// Shared pieces of the nbv Python module: config and argument conversion with errors that name
// the argument, and the map handle the other bindings pass around.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <string>

#include "nbv/core/types.hpp"
#include "nbv/map/clusters.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/simulation/run_config.hpp"

namespace nbv::python {
namespace py = pybind11;

/// A run config from None (the documented defaults), a YAML file path (FileNotFoundError when
/// missing) or a nested dict of the same keys (passed to the loader as JSON, which YAML reads), so
/// unknown keys and bad values are the engine's own errors, naming the key.
simulation::RunConfig runConfigFrom(const py::object& config, const char* argument = "config");

/// A map the module owns (OccupancyMap(...), load) or borrows from a running exploration (then
/// valid only while the Explorer lives; the keep-alive of the property takes care of that).
struct MapHandle {
  std::shared_ptr<map::OccupancyMap> owned;
  const map::OccupancyMap* borrowed = nullptr;
  /// Set while the map is borrowed by a ranking callback: the map may change after it returns.
  std::shared_ptr<bool> alive;
  const map::OccupancyMap& get() const;
  map::OccupancyMap& mutableMap() const;
};

/// Poses (K,7) float64, x y z qx qy qz qw (metres, world frame; geometry_msgs order), each row
/// finite with a non-zero quaternion (normalised here). TypeError / ValueError naming `argument`.
std::vector<Isometry3> posesFrom(const py::handle& poses, const char* argument = "poses");
/// One pose as x y z qx qy qz qw.
void writePose(const Isometry3& T, double* out);
/// Three finite numbers (ValueError naming `argument` otherwise).
Vec3 vec3From(const py::handle& v, const char* argument);
/// A numeric (N,3) array as float64 rows (ints and floats convert; TypeError otherwise).
py::array_t<double, py::array::c_style> pointsF64(const py::handle& a, const char* argument);
/// Voxel indices as (N,3) int32 rows (a copy).
py::array_t<std::int32_t> voxelIndexArray(const std::vector<map::VoxelIndex>& v);
/// Voxel counts and volumes of the exploration volume.
py::dict volumeStatsDict(const map::VolumeStats& s);
/// Unknown-space clusters (paper 3.2) as dicts: voxels (k,3) int32, centroid (3,) m, volume_m3.
py::list clusterList(const std::vector<map::Cluster>& clusters);
/// The exploration volume from a scene name or file, or from (min, max) corners.
Aabb volumeFrom(const py::object& scene, const py::object& volume);

void bindMap(py::module_& m);
void bindEvaluate(py::module_& m);
void bindExplorer(py::module_& m);

}  // namespace nbv::python
