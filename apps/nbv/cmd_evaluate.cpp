// `nbv evaluate`: scores one camera pose against a saved map (paper 3.5-3.6). Wiring only.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/timer.hpp"
#include "nbv/evaluation/view_evaluator.hpp"
#include "nbv/map/clusters.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/scoring/score.hpp"
#include "nbv/simulation/run_config.hpp"
#include "nbv/core/path_checks.hpp"

namespace nbv::cli {
namespace {

struct EvaluateOptions {
  std::string scene = scene::kDefaultScene;
  std::string map_file;
  std::vector<double> pose;
  std::vector<double> joints;
  std::string config_file;
  bool json = false;
};

/// The sections of a run config this command uses (map, camera, evaluation, scoring). The file
/// is read whole by the same loader as `nbv explore`, so a misspelt or empty key anywhere in it is
/// the same error here.
struct EvalSettings {
  map::MapConfig map;
  sensor::CameraIntrinsics camera = sensor::CameraIntrinsics::defaults();
  evaluation::EvaluationConfig evaluation;
  scoring::ScoringConfig scoring;
};

EvalSettings loadSettings(const std::string& file) {
  EvalSettings s;
  if (file.empty()) return s;
  const exploration::ExplorationConfig e = simulation::loadRunConfig(file).exploration;
  s.map = e.map;
  s.camera = e.camera;
  s.evaluation = e.evaluation;
  s.scoring = e.scoring;
  return s;
}

void run(const EvaluateOptions& o) {
  const scene::Scene sc = scene::loadScene(o.scene);
  EvalSettings st = loadSettings(o.config_file);
  if (!pathExists(o.map_file)) throw InputError(o.map_file, "--map", "file does not exist");

  Isometry3 T_W_C;
  if (!o.pose.empty()) {
    if (o.pose.size() != 7) throw InputError("", "--pose", "needs 7 numbers: x y z qw qx qy qz");
    for (double v : o.pose)
      if (!std::isfinite(v)) throw InputError("", "--pose", "values must be finite");
    const Quat q(o.pose[3], o.pose[4], o.pose[5], o.pose[6]);
    if (q.norm() < 1e-9) throw InputError("", "--pose", "quaternion is zero");
    T_W_C = makeIsometry(Vec3(o.pose[0], o.pose[1], o.pose[2]), q);
  } else {
    const robot::RobotModel robot(robot::loadRobotConfig(sc.robot.robot_file), sc.robot.T_W_B);
    if (static_cast<int>(o.joints.size()) != robot.dof())
      throw InputError("", "--joints", "needs " + std::to_string(robot.dof()) + " values, got " +
                                           std::to_string(o.joints.size()));
    VectorX q(robot.dof());
    for (int i = 0; i < robot.dof(); ++i) {
      if (!std::isfinite(o.joints[static_cast<std::size_t>(i)])) throw InputError("", "--joints", "values must be finite");
      q[i] = o.joints[static_cast<std::size_t>(i)];
    }
    if (!robot.withinLimits(q)) throw InputError("", "--joints", "outside the robot's joint limits");
    T_W_C = robot.cameraPose(q);
  }

  Stopwatch sw;
  const auto map = map::loadOccupancyMap(o.map_file, st.map, sc.exploration_volume);
  const double load_ms = sw.elapsedMs();
  const map::InnerOuterVolume io = map::computeInnerOuter(*map);
  const auto evaluator = evaluation::makeEvaluator(st.evaluation, st.camera);
  sw.reset();
  const evaluation::EvaluationContext ctx(*map, evaluator->needs());
  const evaluation::ViewEvaluation e = evaluator->evaluate(ctx, T_W_C);
  const double eval_ms = sw.elapsedMs();
  const double s = scoring::score(e, io, map->resolution(), st.scoring);
  const double vox = map->explorationGrid().voxelVolume();
  const double expected_m3 = static_cast<double>(e.expected()) * vox;

  if (o.json) {
    nlohmann::json j{{"scene", sc.name},
                     {"map", o.map_file},
                     {"pose", formatPose(T_W_C)},
                     {"evaluator", evaluator->name()},
                     {"scoring", st.scoring.type},
                     {"w", st.scoring.w},
                     {"score", s},
                     {"n_first", e.n_first},
                     {"n_posterior", e.n_posterior},
                     {"expected_volume_m3", expected_m3},
                     {"frustum_voxels", e.frustum_voxels},
                     {"rays_cast", e.rays_cast},
                     {"ray_steps", e.ray_steps},
                     {"unknown_outer_m3", io.outer_m3},
                     {"unknown_inner_m3", io.inner_m3},
                     {"load_ms", load_ms},
                     {"evaluate_ms", eval_ms}};
    if (e.metric) j["metric"] = *e.metric;
    std::cout << j.dump() << "\n";
  } else {
    std::printf("pose            %s\n", formatPose(T_W_C).c_str());
    std::printf("evaluator       %s, scoring %s (w = %.3f)\n", evaluator->name().c_str(), st.scoring.type.c_str(),
                st.scoring.w);
    std::printf("score           %.6f\n", s);
    std::printf("n_first         %zu\n", e.n_first);
    std::printf("n_posterior     %zu\n", e.n_posterior);
    if (e.metric) std::printf("metric          %.6g (%s)\n", *e.metric, evaluator->name().c_str());
    std::printf("expected volume %.6f m^3\n", expected_m3);
    std::printf("unknown volume  outer %.4f m^3, inner %.4f m^3\n", io.outer_m3, io.inner_m3);
    std::printf("work            %zu frustum voxels, %zu rays, %zu steps, %.2f ms\n", e.frustum_voxels, e.rays_cast,
                e.ray_steps, eval_ms);
  }
}

}  // namespace

void registerEvaluate(CLI::App& app) {
  auto opts = std::make_shared<EvaluateOptions>();
  CLI::App* cmd = app.add_subcommand("evaluate", "score one camera pose against a saved map (Algorithm 1, Eq. 2)");
  cmd->add_option("--scene", opts->scene, "built-in scene name or scene file")->capture_default_str();
  cmd->add_option("--map", opts->map_file, "occupancy map (.bt or .ot)")->required();
  auto* pose = cmd->add_option("--pose", opts->pose, "camera optical frame: x y z qw qx qy qz")->expected(7);
  auto* joints = cmd->add_option("--joints", opts->joints, "arm joint angles (rad); camera pose by forward kinematics")
                     ->expected(1, 32);
  pose->excludes(joints);
  cmd->add_option("--config", opts->config_file, "run config; its map, camera, evaluation and scoring sections are used");
  cmd->add_flag("--json", opts->json, "one JSON object instead of text");
  cmd->callback([opts, pose, joints] {
    if (pose->count() == 0 && joints->count() == 0) throw InputError("", "--pose/--joints", "give one of them");
    run(*opts);
  });
}

}  // namespace nbv::cli
