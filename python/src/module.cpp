// The nbv Python module (docs/PYTHON.md): engine errors become Python exceptions, never a crash.
#include <filesystem>

#include "common.hpp"
#include "nbv/core/error.hpp"
#include "nbv/robot_meshes/robot_meshes.hpp"
#include "nbv/scene/scene.hpp"

namespace nbv::python {

simulation::RunConfig runConfigFrom(const py::object& config, const char* argument) {
  if (config.is_none()) return simulation::parseRunConfig("", "defaults");
  if (py::isinstance<py::str>(config) || py::hasattr(config, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(config));
    if (!std::filesystem::exists(path)) {
      PyErr_SetString(PyExc_FileNotFoundError, (std::string(argument) + ": no such file: " + path).c_str());
      throw py::error_already_set();
    }
    return simulation::loadRunConfig(path);
  }
  if (py::isinstance<py::dict>(config)) {
    const std::string text = py::str(py::module_::import("json").attr("dumps")(config));
    return simulation::parseRunConfig(text == "{}" ? "" : text, std::string(argument) + " (dict)");
  }
  throw py::type_error(std::string(argument) + ": expected None, a YAML file path or a dict, got " +
                       std::string(py::str(py::type::of(config).attr("__name__"))));
}

const map::OccupancyMap& MapHandle::get() const {
  if (owned) return *owned;
  if (!borrowed || (alive && !*alive))
    throw py::value_error("map: this map was lent to a ranking callback and is no longer valid; copy what you need");
  return *borrowed;
}

map::OccupancyMap& MapHandle::mutableMap() const {
  if (!owned) throw py::value_error("map: the exploration's map is read-only");
  return *owned;
}

std::vector<Isometry3> posesFrom(const py::handle& poses, const char* argument) {
  const std::string name(argument);
  if (!py::isinstance<py::array>(poses) && !py::isinstance<py::list>(poses) && !py::isinstance<py::tuple>(poses))
    throw py::type_error(name + ": expected a (K,7) array of x y z qx qy qz qw");
  py::array raw = py::array::ensure(poses);
  if (!raw || (raw.dtype().kind() != 'f' && raw.dtype().kind() != 'i' && raw.dtype().kind() != 'u'))
    throw py::type_error(name + ": expected a numeric (K,7) array, got dtype " +
                         (raw ? std::string(py::str(raw.dtype())) : std::string("object")));
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(raw);
  if (a.ndim() == 1 && a.shape(0) == 7) a = a.reshape({1, 7});
  if (a.ndim() != 2 || a.shape(1) != 7)
    throw py::value_error(name + ": expected shape (K,7) (x y z qx qy qz qw), got " +
                          std::string(py::str(raw.attr("shape"))));
  std::vector<Isometry3> out;
  out.reserve(static_cast<std::size_t>(a.shape(0)));
  const auto r = a.unchecked<2>();
  for (py::ssize_t k = 0; k < a.shape(0); ++k) {
    for (py::ssize_t j = 0; j < 7; ++j)
      if (!std::isfinite(r(k, j)))
        throw py::value_error(name + ": row " + std::to_string(k) + " is not finite");
    const Quat q(r(k, 6), r(k, 3), r(k, 4), r(k, 5));
    if (q.norm() < 1e-9) throw py::value_error(name + ": row " + std::to_string(k) + " has a zero quaternion");
    out.push_back(makeIsometry(Vec3(r(k, 0), r(k, 1), r(k, 2)), q.normalized()));
  }
  return out;
}

void writePose(const Isometry3& T, double* out) {
  const Quat q(T.rotation());
  const Vec3 p = T.translation();
  out[0] = p.x(), out[1] = p.y(), out[2] = p.z();
  out[3] = q.x(), out[4] = q.y(), out[5] = q.z(), out[6] = q.w();
}

Vec3 vec3From(const py::handle& v, const char* argument) {
  py::array a = py::array::ensure(v);
  if (!a || (a.dtype().kind() != 'f' && a.dtype().kind() != 'i' && a.dtype().kind() != 'u'))
    throw py::type_error(std::string(argument) + ": expected 3 numbers");
  auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (d.size() != 3) throw py::value_error(std::string(argument) + ": expected 3 numbers, got " + std::to_string(d.size()));
  const Vec3 out(d.data()[0], d.data()[1], d.data()[2]);
  if (!out.allFinite()) throw py::value_error(std::string(argument) + ": not finite");
  return out;
}

py::array_t<double, py::array::c_style> pointsF64(const py::handle& h, const char* argument) {
  py::array a = py::array::ensure(h);
  if (!a || (a.dtype().kind() != 'f' && a.dtype().kind() != 'i' && a.dtype().kind() != 'u'))
    throw py::type_error(std::string(argument) + ": expected a numeric (N,3) array");
  auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (d.ndim() == 1 && d.shape(0) == 3) d = d.reshape({1, 3});
  if (d.ndim() != 2 || d.shape(1) != 3)
    throw py::value_error(std::string(argument) + ": expected shape (N,3), got " +
                          std::string(py::str(a.attr("shape"))));
  return d;
}

py::array_t<std::int32_t> voxelIndexArray(const std::vector<map::VoxelIndex>& v) {
  py::array_t<std::int32_t> out({static_cast<py::ssize_t>(v.size()), py::ssize_t(3)});
  auto w = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int j = 0; j < 3; ++j) w(static_cast<py::ssize_t>(i), j) = v[i][j];
  return out;
}

py::dict volumeStatsDict(const map::VolumeStats& s) {
  py::dict d;
  d["voxels"] = s.voxels, d["unknown"] = s.unknown, d["free"] = s.free, d["occupied"] = s.occupied;
  d["voxel_volume_m3"] = s.voxel_volume_m3;
  d["known_fraction"] = s.knownFraction();
  d["unknown_volume_m3"] = s.unknownVolume();
  d["known_volume_m3"] = s.knownVolume();
  return d;
}

py::list clusterList(const std::vector<map::Cluster>& clusters) {
  py::list out;
  for (const map::Cluster& c : clusters) {
    py::dict d;
    d["voxels"] = voxelIndexArray(c.voxels);
    d["centroid"] = py::array_t<double>(3, c.centroid_W.data());
    d["volume_m3"] = c.volume_m3;
    out.append(d);
  }
  return out;
}

Aabb volumeFrom(const py::object& scene, const py::object& volume) {
  if (!volume.is_none()) {
    if (!scene.is_none()) throw py::value_error("scene, volume: give one of them");
    py::sequence s = volume.cast<py::sequence>();
    if (s.size() != 2) throw py::value_error("volume: expected (min, max) corners");
    Aabb box{vec3From(s[0], "volume[0]"), vec3From(s[1], "volume[1]")};
    if (!(box.max.array() > box.min.array()).all()) throw py::value_error("volume: max must exceed min on every axis");
    return box;
  }
  const std::string name = scene.is_none() ? std::string(scene::kDefaultScene) : py::str(scene).cast<std::string>();
  return scene::loadScene(name).exploration_volume;
}

}  // namespace nbv::python

PYBIND11_MODULE(_nbv, m) {
  namespace py = pybind11;
  m.doc() = "nbv-explorer: the map, Algorithm 1, Eq. 2 and the exploration loop (docs/PYTHON.md)";
  nbv::robot_meshes::install();  // nbv.RobotModel and friends accept URDF collision meshes
  // InputError is bad input by definition: ValueError, whose message names the file/key/argument.
  static py::exception<nbv::InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const nbv::InputError& e) {
      input_error(e.what());
    } catch (const nbv::IoError& e) {
      // A disk that is full or refuses a write: the run directory stays resumable.
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });
  nbv::python::bindMap(m);
  nbv::python::bindEvaluate(m);
  nbv::python::bindExplorer(m);
}
