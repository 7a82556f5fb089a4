// nbv.OccupancyMap: the engine's map (paper 3.1) over numpy arrays.
#include <pybind11/stl.h>

#include <cstring>
#include <filesystem>
#include <limits>

#include "common.hpp"
#include "nbv/map/clusters.hpp"

namespace nbv::python {
namespace {

py::dict integrationDict(const map::IntegrationStats& s) {
  py::dict d;
  d["points_in"] = s.points_in, d["points_used"] = s.points_used, d["dropped_invalid"] = s.dropped_invalid;
  d["dropped_outside_filter"] = s.dropped_outside_filter, d["truncated_max_range"] = s.truncated_max_range;
  d["far_points_carved"] = s.far_points_carved, d["no_return_in"] = s.no_return_in;
  d["no_return_used"] = s.no_return_used;
  return d;
}

/// (N,3) float32 points copied into the engine's vector (Vec3f rows are 12 packed bytes, so one
/// memcpy). Strict dtype: a float64 cloud converted silently would hide a 2x copy and rounding.
std::vector<Vec3f> cloudFrom(const py::handle& h, const char* argument) {
  py::array a = py::array::ensure(h);
  if (!a) throw py::type_error(std::string(argument) + ": expected a (N,3) float32 array");
  if (!a.dtype().is(py::dtype::of<float>()))
    throw py::type_error(std::string(argument) + ": expected dtype float32, got " + std::string(py::str(a.dtype())));
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error(std::string(argument) + ": expected shape (N,3), got " + std::string(py::str(a.attr("shape"))));
  auto c = py::array_t<float, py::array::c_style>::ensure(a);
  std::vector<Vec3f> out(static_cast<std::size_t>(c.shape(0)));
  static_assert(sizeof(Vec3f) == 3 * sizeof(float), "Vec3f must be packed");
  if (!out.empty()) std::memcpy(static_cast<void*>(out.data()), c.data(), out.size() * sizeof(Vec3f));
  return out;
}

std::vector<map::VoxelIndex> indicesOf(const map::OccupancyMap& m, const py::handle& xyz) {
  const auto p = pointsF64(xyz, "xyz");
  const auto r = p.unchecked<2>();
  std::vector<map::VoxelIndex> idx(static_cast<std::size_t>(p.shape(0)));
  for (py::ssize_t i = 0; i < p.shape(0); ++i) {
    const Vec3 q(r(i, 0), r(i, 1), r(i, 2));
    if (!q.allFinite()) throw py::value_error("xyz: row " + std::to_string(i) + " is not finite");
    idx[static_cast<std::size_t>(i)] = m.explorationGrid().indexOf(q);
  }
  return idx;
}

void requireFile(const std::string& path, const char* argument) {
  if (!std::filesystem::exists(path)) {
    PyErr_SetString(PyExc_FileNotFoundError, (std::string(argument) + ": no such file: " + path).c_str());
    throw py::error_already_set();
  }
}

}  // namespace

void bindMap(py::module_& m) {
  py::class_<MapHandle>(m, "OccupancyMap",
                        "Occupancy map of one exploration volume (paper 3.1, OctoMap semantics). Metres, world frame.")
      .def(py::init([](const py::object& config, const py::object& scene, const py::object& volume) {
             const simulation::RunConfig rc = runConfigFrom(config);
             MapHandle h;
             h.owned = map::makeOccupancyMap(rc.exploration.map, volumeFrom(scene, volume));
             return h;
           }),
           py::arg("config") = py::none(), py::kw_only(), py::arg("scene") = py::none(),
           py::arg("volume") = py::none(),
           "config: None, a run-config YAML path or dict (its map: section is used); the exploration volume "
           "from scene (a built-in name or scene file; default shelf_cabinet) or volume=((x,y,z)min, (x,y,z)max), metres")
      .def_static(
          "load",
          [](const std::string& path, const py::object& config, const py::object& scene, const py::object& volume) {
            requireFile(path, "path");
            const simulation::RunConfig rc = runConfigFrom(config);
            const Aabb box = volumeFrom(scene, volume);
            MapHandle h;
            py::gil_scoped_release release;
            h.owned = map::loadOccupancyMap(path, rc.exploration.map, box);
            return h;
          },
          py::arg("path"), py::arg("config") = py::none(), py::kw_only(), py::arg("scene") = py::none(),
          py::arg("volume") = py::none(), "reads a .bt or .ot file (its resolution must equal the config's)")
      .def(
          "integrate",
          [](const MapHandle& h, const py::handle& points, const py::handle& origin, const py::object& no_return) {
            PointCloud cloud;
            cloud.points_W = cloudFrom(points, "points");
            cloud.origin_W = vec3From(origin, "origin");
            if (!no_return.is_none()) cloud.no_return_W = cloudFrom(no_return, "no_return");
            map::OccupancyMap& mm = h.mutableMap();
            map::IntegrationStats s;
            {
              py::gil_scoped_release release;
              s = mm.integrate(cloud);
            }
            return integrationDict(s);
          },
          py::arg("points"), py::arg("origin"), py::arg("no_return") = py::none(),
          "inserts one scan: points (N,3) float32 in the world frame (m), origin the sensor's optical centre; "
          "no_return (M,3) float32 ends of rays that returned nothing. Copies the points once.")
      .def(
          "state",
          [](const MapHandle& h, const py::handle& xyz) {
            const map::OccupancyMap& mm = h.get();
            const auto idx = indicesOf(mm, xyz);
            py::array_t<std::uint8_t> out(static_cast<py::ssize_t>(idx.size()));
            std::uint8_t* w = out.mutable_data();
            {
              py::gil_scoped_release release;
              for (std::size_t i = 0; i < idx.size(); ++i) w[i] = static_cast<std::uint8_t>(mm.state(idx[i]));
            }
            return out;
          },
          py::arg("xyz"), "states of the voxels holding the points (N,3) m: 0 unknown, 1 free, 2 occupied")
      .def(
          "log_odds",
          [](const MapHandle& h, const py::handle& xyz) {
            const map::OccupancyMap& mm = h.get();
            const auto idx = indicesOf(mm, xyz);
            py::array_t<float> out(static_cast<py::ssize_t>(idx.size()));
            float* w = out.mutable_data();
            {
              py::gil_scoped_release release;
              for (std::size_t i = 0; i < idx.size(); ++i) {
                const auto l = mm.logOdds(idx[i]);
                w[i] = l ? *l : std::numeric_limits<float>::quiet_NaN();
              }
            }
            return out;
          },
          py::arg("xyz"), "occupancy log-odds of the voxels holding the points, NaN where unknown")
      .def(
          "voxel_index", [](const MapHandle& h, const py::handle& xyz) { return voxelIndexArray(indicesOf(h.get(), xyz)); },
          py::arg("xyz"), "integer voxel indices (N,3) int32 of the points (index = floor(x / resolution))")
      .def(
          "voxel_center",
          [](const MapHandle& h, const py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>& idx) {
            if (idx.ndim() != 2 || idx.shape(1) != 3) throw py::value_error("indices: expected shape (N,3)");
            py::array_t<double> out({idx.shape(0), py::ssize_t(3)});
            const double res = h.get().resolution();
            auto r = idx.unchecked<2>();
            auto w = out.mutable_unchecked<2>();
            for (py::ssize_t i = 0; i < idx.shape(0); ++i)
              for (int j = 0; j < 3; ++j) w(i, j) = (r(i, j) + 0.5) * res;
            return out;
          },
          py::arg("indices"), "centres (N,3) m of voxel indices")
      .def(
          "unknown_voxels",
          [](const MapHandle& h) {
            std::vector<map::VoxelIndex> v;
            {
              py::gil_scoped_release release;
              h.get().unknownVoxels(v);
            }
            return voxelIndexArray(v);
          },
          "unknown voxels of the exploration volume, (M,3) int32 indices in the grid's linear order (a copy)")
      .def(
          "clusters",
          [](const MapHandle& h) {
            std::vector<map::Cluster> cs;
            {
              py::gil_scoped_release release;
              const map::OccupancyMap& mm = h.get();
              cs = map::clusterUnknown(mm.unknownVoxels(), mm.explorationGrid());
            }
            return clusterList(cs);
          },
          "unknown-space clusters (paper 3.2), largest first: dicts of voxels (k,3) int32, centroid (3,) m, volume_m3")
      .def(
          "exploration_states",
          [](const py::object& self) {
            const MapHandle& h = self.cast<const MapHandle&>();
            const map::OccupancyMap& mm = h.get();
            const std::vector<map::VoxelState>& s = mm.explorationStates();
            const map::VoxelIndex d = mm.explorationGrid().dims;
            const std::vector<py::ssize_t> shape{d.z(), d.y(), d.x()};
            // A map lent to a ranking callback outlives nothing: a view could outlive the run.
            if (h.alive) return py::array_t<std::uint8_t>(shape, reinterpret_cast<const std::uint8_t*>(s.data()));
            // A read-only view of the engine's own array (x fastest, so numpy's [z, y, x]); it
            // follows later integrate() calls and keeps the map alive.
            py::array_t<std::uint8_t> a(shape, reinterpret_cast<const std::uint8_t*>(s.data()), self);
            py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
            return a;
          },
          "zero-copy read-only view (nz, ny, nx) uint8 of the exploration grid's states, indexed [z, y, x] "
          "(a copy for the map lent to a ranking callback)")
      .def("save",
           [](const MapHandle& h, const std::string& path) {
             py::gil_scoped_release release;
             h.get().save(path);
           },
           py::arg("path"), ".bt (max-likelihood states) or .ot (full log-odds), by extension")
      .def("stats", [](const MapHandle& h) { return volumeStatsDict(h.get().stats()); },
           "voxel counts and volumes of the exploration volume")
      .def_property_readonly("resolution", [](const MapHandle& h) { return h.get().resolution(); })
      .def_property_readonly("backend", [](const MapHandle& h) { return h.get().backendName(); })
      .def_property_readonly("exploration_volume",
                             [](const MapHandle& h) {
                               const Aabb& b = h.get().explorationVolume();
                               return py::make_tuple(py::array_t<double>(3, b.min.data()),
                                                     py::array_t<double>(3, b.max.data()));
                             })
      .def_property_readonly("grid", [](const MapHandle& h) {
        const map::VoxelGrid& g = h.get().explorationGrid();
        py::dict d;
        d["min_index"] = py::make_tuple(g.min_index.x(), g.min_index.y(), g.min_index.z());
        d["dims"] = py::make_tuple(g.dims.x(), g.dims.y(), g.dims.z());
        d["resolution_m"] = g.resolution_m;
        return d;
      });
}

}  // namespace nbv::python
