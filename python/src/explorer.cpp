// nbv.Explorer: the simulated exploration (simulation::SimulatedRun, the same orchestration as
// `nbv explore`, so one config and seed give the same run directory), with records as dicts of
// numpy arrays and an optional Python ranking (Explorer::setRankingHook).
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <limits>
#include <optional>

#include "common.hpp"
#include "nbv/core/error.hpp"
#include "nbv/io/run_directory.hpp"
#include "nbv/simulation/oracle_cache.hpp"
#include "nbv/simulation/simulated_run.hpp"

namespace nbv::python {
namespace {

using exploration::IterationRecord;
using exploration::StopReason;

py::array_t<double> posesArray(const std::vector<Isometry3>& T) {
  py::array_t<double> out({static_cast<py::ssize_t>(T.size()), py::ssize_t(7)});
  for (std::size_t i = 0; i < T.size(); ++i) writePose(T[i], out.mutable_data(static_cast<py::ssize_t>(i), 0));
  return out;
}

py::array_t<double> jointsArray(const std::vector<VectorX>& q, int dof) {
  py::array_t<double> out({static_cast<py::ssize_t>(q.size()), py::ssize_t(dof)});
  for (std::size_t i = 0; i < q.size(); ++i)
    for (int j = 0; j < dof; ++j) out.mutable_data(static_cast<py::ssize_t>(i), j)[0] = q[i][j];
  return out;
}

/// The candidates of one iteration as columns (sampling order).
py::dict candidatesDict(const std::vector<exploration::CandidateRecord>& cs, int dof) {
  std::vector<Isometry3> T;
  std::vector<VectorX> q;
  const auto K = static_cast<py::ssize_t>(cs.size());
  py::array_t<double> score(K), utility(K), metric(K), travel(K);
  py::array_t<std::int64_t> n_first(K), n_posterior(K);
  py::array_t<std::int32_t> cluster(K);
  py::list status;
  for (py::ssize_t k = 0; k < K; ++k) {
    const exploration::CandidateRecord& c = cs[static_cast<std::size_t>(k)];
    T.push_back(c.candidate.T_W_C);
    q.push_back(c.candidate.joints);
    score.mutable_data()[k] = c.score;
    utility.mutable_data()[k] = c.utility;
    metric.mutable_data()[k] = c.metric ? *c.metric : std::numeric_limits<double>::quiet_NaN();
    travel.mutable_data()[k] = c.travel_m;
    n_first.mutable_data()[k] = static_cast<std::int64_t>(c.n_first);
    n_posterior.mutable_data()[k] = static_cast<std::int64_t>(c.n_posterior);
    cluster.mutable_data()[k] = c.candidate.cluster;
    status.append(planning::toString(c.plan_status));
  }
  py::dict d;
  d["poses"] = posesArray(T), d["joints"] = jointsArray(q, dof), d["cluster"] = cluster;
  d["n_first"] = n_first, d["n_posterior"] = n_posterior, d["score"] = score, d["metric"] = metric;
  d["utility"] = utility, d["travel_m"] = travel, d["plan_status"] = status;
  return d;
}

py::array_t<double> pointsArray(const std::vector<Vec3>& p) {
  py::array_t<double> out({static_cast<py::ssize_t>(p.size()), py::ssize_t(3)});
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int k = 0; k < 3; ++k) out.mutable_data(static_cast<py::ssize_t>(i), k)[0] = p[i][k];
  return out;
}

/// A record as a dict: a visitor of its declaration (records.hpp), so every declared field, the
/// in-memory ones included, reaches Python under its declared key. Voxel and cluster lists become
/// their counts, poses (N,7) and paths (N,dof) / (N,3) arrays, the candidates columns; a judge's
/// figure (precision, recall, observable_known_fraction: the run writer's) is None.
class DictWriter {
 public:
  DictWriter(py::dict& d, int dof) : d_(d), dof_(dof) {}
  template <typename T>
  void operator()(const char* key, const T& value, unsigned /*sinks*/, const char* /*doc*/) {
    d_[key] = convert(value);
  }
  void pose(const Isometry3&, unsigned, const char*) {}  // candidates only: their poses column
  template <typename Fill>
  void object(const char* key, unsigned, const char*, Fill&& fill) {
    py::dict sub;
    DictWriter w(sub, dof_);
    fill(w);
    d_[key] = sub;
  }

 private:
  template <typename T>
  py::object convert(const T& v) const {
    if constexpr (std::is_enum_v<T>) {
      using exploration::toString;
      return py::str(toString(v));
    } else {
      return py::cast(v);
    }
  }
  template <typename T>
  py::object convert(const std::optional<T>& v) const {
    return v ? convert(*v) : py::none();
  }
  py::object convert(const std::vector<map::VoxelIndex>& v) const { return py::int_(v.size()); }
  py::object convert(const std::vector<map::Cluster>& v) const { return py::int_(v.size()); }
  py::object convert(const std::vector<Isometry3>& T) const { return posesArray(T); }
  py::object convert(const std::vector<VectorX>& q) const { return jointsArray(q, dof_); }
  py::object convert(const std::vector<Vec3>& p) const { return pointsArray(p); }
  py::object convert(const std::vector<exploration::CandidateRecord>& c) const { return candidatesDict(c, dof_); }

  py::dict& d_;
  int dof_;
};

py::dict recordDict(const IterationRecord& r, int dof) {
  py::dict d;
  DictWriter w(d, dof);
  exploration::declare(w, r);
  d["stats_after"] = volumeStatsDict(r.stats_after);
  return d;
}

py::dict summaryDict(const exploration::RunSummary& s) {
  py::dict d;
  DictWriter w(d, 0);
  exploration::declare(w, s);
  d["final_stats"] = volumeStatsDict(s.final_stats);
  return d;
}

/// Keeps each iteration's record as a dict (taking the GIL: the loop runs without it).
class RecordObserver : public exploration::ExplorationObserver {
 public:
  explicit RecordObserver(int dof) : dof_(dof) {}
  void onIteration(const IterationRecord& r, const map::OccupancyMap&) override {
    py::gil_scoped_acquire gil;
    records.append(recordDict(r, dof_));
  }
  py::list records;

 private:
  int dof_;
};

class PyExplorer {
 public:
  PyExplorer(const py::object& scene, const py::object& config, const std::string& out,
             const std::optional<std::uint64_t>& seed, bool oracle, const py::object& cache_dir, bool force) {
    simulation::SimulatedRunOptions o;
    o.config = runConfigFrom(config);
    if (py::isinstance<py::str>(config) || py::hasattr(config, "__fspath__"))
      o.config_file = py::str(py::module_::import("os").attr("fspath")(config));
    o.force = force;
    if (seed) o.config.exploration.seed = *seed;
    o.scene = scene.is_none() ? std::string(scene::kDefaultScene) : py::str(scene).cast<std::string>();
    o.out_dir = out;
    o.oracle = oracle;
    o.oracle_options.cache_dir =
        cache_dir.is_none() ? simulation::defaultCacheDir() : py::str(cache_dir).cast<std::string>();
    {
      py::gil_scoped_release release;
      run_ = std::make_unique<simulation::SimulatedRun>(o);
    }
    init();
  }
  /// Continues an interrupted run directory.
  PyExplorer(const std::string& dir, const py::object& cache_dir) {
    simulation::OracleOptions oo;
    oo.cache_dir = cache_dir.is_none() ? simulation::defaultCacheDir() : py::str(cache_dir).cast<std::string>();
    {
      py::gil_scoped_release release;
      run_ = std::make_unique<simulation::SimulatedRun>(dir, oo);
    }
    init();
  }

  /// To a stop condition. Ctrl-C (SIGINT) ends it at the next iteration boundary, after that
  /// iteration's checkpoint, with KeyboardInterrupt: the directory resumes (Explorer.resume).
  py::dict run() {
    requireNotDone();
    exploration::RunSummary s;
    guarded([&] {
      py::gil_scoped_release release;
      // Explorer::run continues an explorer that step() has begun.
      s = run_->run(&observer_, [this] { checkSignals(); });
    });
    py::dict d = finished(s);
    raisePendingInterrupt();
    return d;
  }

  /// One iteration: its record (None when the iteration stopped before recording one).
  py::object step() {
    requireNotDone();
    const std::size_t before = py::len(observer_.records);
    StopReason r = StopReason::None;
    guarded([&] {
      py::gil_scoped_release release;
      if (!begun_) {
        begun_ = true;
        r = run_->begin(&observer_);
      }
      if (r == StopReason::None) r = run_->step(&observer_);
    });
    py::object rec = py::len(observer_.records) > before ? observer_.records[py::len(observer_.records) - 1]
                                                         : py::object(py::none());
    if (r != StopReason::None) {
      exploration::RunSummary s;
      guarded([&] {
        py::gil_scoped_release release;
        s = run_->finish(r, &observer_);
      });
      finished(s);
    }
    raisePendingInterrupt();
    return rec;
  }

  void setRanking(const py::object& fn) {
    if (fn.is_none()) {
      run_->explorer().setRankingHook({});
      return;
    }
    if (!PyCallable_Check(fn.ptr())) throw py::type_error("ranking: expected a callable (map, candidates) -> utilities");
    auto error = error_;
    auto interrupt = interrupt_;
    const int dof = dof_;
    py::object f = fn;
    simulation::SimulatedRun* run = run_.get();
    run_->explorer().setRankingHook([f, error, interrupt, run, dof](const map::OccupancyMap& m,
                                                    const std::vector<exploration::CandidateRecord>& cs,
                                                    const std::vector<evaluation::ViewEvaluation>&) {
      py::gil_scoped_acquire gil;
      auto alive = std::make_shared<bool>(true);
      std::vector<double> u;
      try {
        MapHandle h;
        h.borrowed = &m;
        h.alive = alive;
        py::object result = f(py::cast(h), candidatesDict(cs, dof));
        auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(result);
        if (!a || a.ndim() != 1)
          throw py::value_error("ranking: the callable must return one number per candidate");
        u.assign(a.data(), a.data() + a.size());
      } catch (py::error_already_set& e) {
        *alive = false;
        if (e.matches(PyExc_KeyboardInterrupt)) {
          // Ctrl-C while Python ran the callback: the loop drops this iteration at its next
          // stage boundary, so the previous checkpoint stays the run's state.
          *interrupt = std::make_shared<py::error_already_set>(std::move(e));
          run->requestStop();
          return std::vector<double>(cs.size(), 0.0);
        }
        const std::string what = e.what();
        *error = std::make_shared<py::error_already_set>(std::move(e));
        throw InputError("", "ranking", what);
      } catch (const py::builtin_exception& e) {
        *alive = false;
        throw InputError("", "ranking", e.what());
      }
      *alive = false;
      return u;
    });
  }

  py::object map() {
    MapHandle h;
    h.borrowed = &run_->explorer().map();
    return py::cast(h);
  }
  py::list records() const { return observer_.records; }
  py::object summary() const { return summary_; }
  bool done() const { return done_; }
  void requestStop() { run_->requestStop(); }

 private:
  void init() {
    dof_ = run_->world().robot().dof();
    observer_ = RecordObserver(dof_);
    error_ = std::make_shared<std::shared_ptr<py::error_already_set>>();
    interrupt_ = std::make_shared<std::shared_ptr<py::error_already_set>>();
  }
  /// Between iterations (the loop's thread, which is Python's main thread when run() was called
  /// there): Python's own SIGINT handler only sets a flag while the loop runs without the GIL,
  /// so it is polled here; a KeyboardInterrupt asks the loop to stop before the next iteration.
  void checkSignals() {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      *interrupt_ = std::make_shared<py::error_already_set>();
      run_->requestStop();
    }
  }
  void raisePendingInterrupt() {
    if (!*interrupt_) return;
    auto e = std::move(*interrupt_);
    *interrupt_ = nullptr;
    throw py::error_already_set(std::move(*e));
  }
  void requireNotDone() const {
    if (done_) throw py::value_error("Explorer: the run has finished; make a new Explorer");
  }
  /// Runs `f`; a Python exception raised in the ranking callback is re-raised as itself.
  template <class F>
  void guarded(F&& f) {
    try {
      f();
    } catch (const InputError&) {
      if (*error_) {
        auto e = std::move(*error_);
        *error_ = nullptr;
        throw py::error_already_set(std::move(*e));
      }
      throw;
    }
  }
  py::dict finished(const exploration::RunSummary& s) {
    done_ = true;
    // The run is over: its directory may be resumed (when interrupted) or reused at once, also
    // while this object (and its map) lives on.
    run_->releaseDirectory();
    py::dict d = summaryDict(s);
    d["collisions"] = run_->collisions();
    summary_ = d;
    return d;
  }

  std::unique_ptr<simulation::SimulatedRun> run_;
  RecordObserver observer_{0};
  std::shared_ptr<std::shared_ptr<py::error_already_set>> error_;
  std::shared_ptr<std::shared_ptr<py::error_already_set>> interrupt_;  // a Ctrl-C seen in the loop
  int dof_ = 0;
  bool begun_ = false;
  bool done_ = false;
  py::object summary_ = py::none();
};

}  // namespace

void bindExplorer(py::module_& m) {
  py::class_<PyExplorer>(m, "_Explorer")
      .def(py::init<const py::object&, const py::object&, const std::string&, const std::optional<std::uint64_t>&, bool,
                    const py::object&, bool>(),
           py::arg("scene"), py::arg("config"), py::arg("out"), py::arg("seed"), py::arg("oracle"), py::arg("cache_dir"),
           py::arg("force"))
      .def(py::init<const std::string&, const py::object&>(), py::arg("resume"), py::arg("cache_dir"))
      .def("run", &PyExplorer::run)
      .def("step", &PyExplorer::step)
      .def("set_ranking", &PyExplorer::setRanking)
      .def("request_stop", &PyExplorer::requestStop)
      .def_property_readonly("map", &PyExplorer::map, py::keep_alive<0, 1>())
      .def_property_readonly("records", &PyExplorer::records)
      .def_property_readonly("summary", &PyExplorer::summary)
      .def_property_readonly("done", &PyExplorer::done);
}

}  // namespace nbv::python
