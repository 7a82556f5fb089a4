// nbv.evaluate and nbv.sample_views: Algorithm 1 (or the per-pixel baseline, or a metric) with
// Eq. 2 on many poses at once, and the conditional random view sampling of paper 3.3.
#include <pybind11/stl.h>

#include <limits>

#include "common.hpp"
#include "nbv/core/rng.hpp"
#include "nbv/core/timer.hpp"
#include "nbv/evaluation/view_evaluator.hpp"
#include "nbv/map/clusters.hpp"
#include "nbv/planning/collision_checker.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/scoring/score.hpp"
#include "nbv/views/view_sampler.hpp"

namespace nbv::python {
namespace {

py::dict evaluate(const MapHandle& h, const py::handle& poses_in, const py::object& config,
                  const py::object& method, bool voxels, unsigned threads) {
  simulation::RunConfig rc = runConfigFrom(config);
  exploration::ExplorationConfig& e = rc.exploration;
  if (!method.is_none()) {
    e.evaluation.type = py::str(method).cast<std::string>();
    e.evaluation.validate("method");
  }
  if (threads) e.evaluation.threads = threads;
  const std::vector<Isometry3> poses = posesFrom(poses_in, "poses");
  const map::OccupancyMap& mm = h.get();
  std::vector<evaluation::ViewEvaluation> evals;
  std::vector<double> scores(poses.size());
  map::InnerOuterVolume io;
  std::string name;
  double engine_ms = 0;
  {
    py::gil_scoped_release release;
    const auto evaluator = evaluation::makeEvaluator(e.evaluation, e.camera);
    name = evaluator->name();
    io = map::computeInnerOuter(mm);
    Stopwatch sw;
    const evaluation::EvaluationContext ctx(mm, evaluator->needs());
    evals = evaluation::evaluateAll(*evaluator, ctx, poses, e.evaluation.threads);
    engine_ms = sw.elapsedMs();
    const auto scorer = scoring::makeScorer(e.scoring);
    for (std::size_t k = 0; k < evals.size(); ++k) scores[k] = scorer->score(evals[k], io, mm.resolution());
  }
  const auto K = static_cast<py::ssize_t>(poses.size());
  py::array_t<std::int64_t> n_first(K), n_posterior(K), rays(K), steps(K), frustum(K);
  py::array_t<double> score(K), metric(K);
  for (py::ssize_t k = 0; k < K; ++k) {
    const evaluation::ViewEvaluation& v = evals[static_cast<std::size_t>(k)];
    n_first.mutable_data()[k] = static_cast<std::int64_t>(v.n_first);
    n_posterior.mutable_data()[k] = static_cast<std::int64_t>(v.n_posterior);
    rays.mutable_data()[k] = static_cast<std::int64_t>(v.rays_cast);
    steps.mutable_data()[k] = static_cast<std::int64_t>(v.ray_steps);
    frustum.mutable_data()[k] = static_cast<std::int64_t>(v.frustum_voxels);
    score.mutable_data()[k] = scores[static_cast<std::size_t>(k)];
    metric.mutable_data()[k] = v.metric ? *v.metric : std::numeric_limits<double>::quiet_NaN();
  }
  py::dict d;
  d["evaluator"] = name;
  d["scoring"] = e.scoring.type;
  d["n_first"] = n_first, d["n_posterior"] = n_posterior, d["score"] = score, d["metric"] = metric;
  d["rays_cast"] = rays, d["ray_steps"] = steps, d["frustum_voxels"] = frustum;
  d["evaluate_ms"] = engine_ms;  // the context and evaluateAll, what `nbv evaluate` times
  d["unknown_outer_m3"] = io.outer_m3, d["unknown_inner_m3"] = io.inner_m3;
  if (voxels) {
    py::list lists, posterior;
    for (const evaluation::ViewEvaluation& v : evals) {
      lists.append(voxelIndexArray(v.expected_voxels));
      posterior.append(py::array_t<std::uint8_t>(static_cast<py::ssize_t>(v.expected_posterior.size()),
                                                 v.expected_posterior.data()));
    }
    d["expected_voxels"] = lists;
    d["expected_posterior"] = posterior;
  }
  return d;
}

py::dict sampleViews(const MapHandle& h, const py::object& scene_name, const py::object& config,
                     std::uint64_t rng_seed, const py::object& joints_in) {
  const simulation::RunConfig rc = runConfigFrom(config);
  const exploration::ExplorationConfig& e = rc.exploration;
  const std::string name = scene_name.is_none() ? std::string(scene::kDefaultScene) : py::str(scene_name).cast<std::string>();
  const scene::Scene sc = scene::loadScene(name);
  const robot::RobotModel robot(robot::loadRobotConfig(sc.robot.robot_file), sc.robot.T_W_B);
  VectorX q(robot.dof());
  if (joints_in.is_none()) {
    for (int i = 0; i < robot.dof(); ++i) q[i] = sc.robot.start_joints.at(static_cast<std::size_t>(i));
  } else {
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(joints_in);
    if (!a || a.size() != robot.dof())
      throw py::value_error("joints: expected " + std::to_string(robot.dof()) + " joint angles (rad)");
    for (int i = 0; i < robot.dof(); ++i) q[i] = a.data()[i];
    if (!q.allFinite()) throw py::value_error("joints: not finite");
    if (!robot.withinLimits(q)) throw py::value_error("joints: outside the robot's joint limits");
  }
  const map::OccupancyMap& mm = h.get();
  views::SamplingResult res;
  std::vector<map::Cluster> clusters;
  {
    py::gil_scoped_release release;
    clusters = map::clusterUnknown(mm.unknownVoxels(), mm.explorationGrid());
    const planning::CollisionChecker checker(robot, mm, e.planning.collision);
    Rng rng(rng_seed);
    res = views::sampleViews(mm, clusters, robot, e.camera, q, e.sampling, rng,
                             [&checker](const VectorX& qq) { return checker.isValid(qq); });
  }
  const auto K = static_cast<py::ssize_t>(res.candidates.size());
  py::array_t<double> poses({K, py::ssize_t(7)}), joints({K, py::ssize_t(robot.dof())});
  py::array_t<std::int32_t> cluster(K);
  for (py::ssize_t k = 0; k < K; ++k) {
    const views::Candidate& c = res.candidates[static_cast<std::size_t>(k)];
    writePose(c.T_W_C, poses.mutable_data(k, 0));
    for (int j = 0; j < robot.dof(); ++j) joints.mutable_data(k, j)[0] = c.joints[j];
    cluster.mutable_data()[k] = c.cluster;
  }
  py::dict d;
  d["poses"] = poses, d["joints"] = joints, d["cluster"] = cluster, d["clusters"] = clusterList(clusters);
  d["attempts"] = res.stats.attempts, d["goal_in_collision"] = res.stats.goal_in_collision;
  return d;
}

}  // namespace

void bindEvaluate(py::module_& m) {
  m.def("evaluate", &evaluate, py::arg("map"), py::arg("poses"), py::arg("config") = py::none(),
        py::arg("method") = py::none(), py::arg("voxels") = false, py::arg("threads") = 0u,
        "Evaluates camera poses (K,7: x y z qx qy qz qw, optical frame in the world frame, m) on the map: "
        "counts (Algorithm 1 or config/method), Eq. 2 scores, optionally the expected voxels per pose. "
        "Runs on the engine's threads with the GIL released.");
  m.def("sample_views", &sampleViews, py::arg("map"), py::arg("scene") = py::none(), py::arg("config") = py::none(),
        py::arg("rng_seed") = 1, py::arg("joints") = py::none(),
        "Conditional random view sampling (paper 3.3, Eq. 1) for the scene's robot: poses (K,7), joints (K,dof), "
        "the cluster each was aimed at, and the clusters.");
}

}  // namespace nbv::python
