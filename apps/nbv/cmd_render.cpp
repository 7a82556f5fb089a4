// `nbv render`: one simulated depth frame of a scene, from the start configuration, a joint vector
// or a camera pose; writes cloud.ply, depth.png and render.json.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/point_cloud.hpp"
#include "nbv/core/timer.hpp"
#include "nbv/io/engine_config.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/scene/ray_caster.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/sensor/camera.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"
#include "nbv/simulation/arm_geometry.hpp"

namespace nbv::cli {

namespace {

struct RenderArgs {
  std::string scene = scene::kDefaultScene;
  std::vector<double> joints;
  std::vector<double> pose;
  bool no_noise = false;
  bool no_arm = false;
  std::uint64_t seed = 1;
  unsigned threads = 0;
  std::string out;
};

std::string joinNumbers(const std::vector<double>& v) {
  std::ostringstream s;
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? " " : "") << v[i];
  return s.str();
}

/// --pose x y z qw qx qy qz: the camera optical frame in the world; the quaternion must be unit.
Isometry3 poseFromArgs(const std::vector<double>& p) {
  if (p.size() != 7)
    throw InputError("", "--pose", "expected 7 numbers 'x y z qw qx qy qz', got " + std::to_string(p.size()));
  for (double v : p)
    if (!std::isfinite(v)) throw InputError("", "--pose", "values must be finite, got '" + joinNumbers(p) + "'");
  const Quat q(p[3], p[4], p[5], p[6]);
  if (std::abs(q.norm() - 1.0) > 1e-3)
    throw InputError("", "--pose",
                     "quaternion (qw qx qy qz) must be unit, norm is " + std::to_string(q.norm()) + " in '" +
                         joinNumbers(p) + "'");
  return makeIsometry(Vec3(p[0], p[1], p[2]), q);
}

void run(const RenderArgs& a) {
  if (!a.joints.empty() && !a.pose.empty())
    throw InputError("", "--joints", "give either --joints or --pose, not both");
  const scene::Scene sc = scene::loadScene(a.scene);

  Isometry3 T_W_C;
  std::string pose_source;
  std::vector<double> q_used;
  std::optional<simulation::ArmGeometry> arm;  // the robot's own links, when the pose comes from joints
  if (!a.pose.empty()) {
    T_W_C = poseFromArgs(a.pose);
    pose_source = "pose";
  } else {
    const robot::RobotModel model(robot::loadRobotConfig(sc.robot.robot_file), sc.robot.T_W_B);
    if (a.joints.empty()) {
      scene::checkStartJoints(sc, model.dof());
      q_used = sc.robot.start_joints;
      pose_source = "start_joints";
    } else {
      if (static_cast<int>(a.joints.size()) != model.dof())
        throw InputError("", "--joints",
                         "expected " + std::to_string(model.dof()) + " joint angles, got " +
                             std::to_string(a.joints.size()) + ": '" + joinNumbers(a.joints) + "'");
      q_used = a.joints;
      pose_source = "joints";
    }
    const VectorX q = Eigen::Map<const VectorX>(q_used.data(), static_cast<Eigen::Index>(q_used.size()));
    if (!model.withinLimits(q))
      throw InputError(pose_source == "joints" ? "" : sc.file, pose_source == "joints" ? "--joints" : "robot.start_joints",
                       "configuration '" + joinNumbers(q_used) + "' is outside the joint limits");
    T_W_C = model.cameraPose(q);
    if (!a.no_arm) arm.emplace(model, q);
  }

  const sensor::CameraIntrinsics intr = sensor::CameraIntrinsics::defaults();
  sensor_sim::DepthNoise noise;
  noise.enabled = !a.no_noise;

  Stopwatch build_clock;
  const scene::RayCaster caster(sc);
  const double build_ms = build_clock.elapsedMs();
  const sensor_sim::DepthRenderer renderer(caster, intr, noise, a.threads);
  Rng rng(a.seed);
  Stopwatch render_clock;
  const sensor_sim::Frame frame = renderer.render(T_W_C, rng, arm ? &*arm : nullptr);
  const double render_ms = render_clock.elapsedMs();

  std::size_t inside = 0;
  for (const auto& p : frame.cloud.points_W) inside += sc.exploration_volume.contains(p.cast<double>()) ? 1 : 0;

  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec) throw InputError("", "--out", "cannot create directory '" + a.out + "': " + ec.message());
  const fs::path out(a.out);
  writePlyPoints((out / "cloud.ply").string(), frame.cloud.points_W);
  sensor_sim::writeDepthPng((out / "depth.png").string(), frame.depth);

  const Quat qc(T_W_C.rotation());
  nlohmann::json j;
  j["scene"] = sc.name;
  j["scene_file"] = sc.file;
  j["pose_source"] = pose_source;
  if (!q_used.empty()) j["joints_rad"] = q_used;
  j["T_W_C"] = {{"position", {T_W_C.translation().x(), T_W_C.translation().y(), T_W_C.translation().z()}},
                {"quaternion_wxyz", {qc.w(), qc.x(), qc.y(), qc.z()}},
                {"text", formatPose(T_W_C)}};
  j["intrinsics"] = io::configToJson(intr);
  j["noise"] = io::configToJson(noise);
  j["seed"] = a.seed;
  j["points"] = frame.cloud.size();
  j["points_in_exploration_volume"] = inside;
  j["arm_rendered"] = arm.has_value();
  j["arm_pixels"] = frame.geometry_pixels;
  j["exploration_volume"] = {{"min", {sc.exploration_volume.min.x(), sc.exploration_volume.min.y(), sc.exploration_volume.min.z()}},
                             {"max", {sc.exploration_volume.max.x(), sc.exploration_volume.max.y(), sc.exploration_volume.max.z()}},
                             {"volume_m3", sc.exploration_volume.volume()}};
  j["timing_ms"] = {{"bvh_build", build_ms}, {"render", render_ms}};
  std::ofstream js(out / "render.json");
  if (!js) throw InputError((out / "render.json").string(), "", "cannot open for writing");
  js << j.dump(2) << "\n";

  std::cout << "scene " << sc.name << ", camera " << formatPose(T_W_C) << " (" << pose_source << ")\n"
            << frame.cloud.size() << " points, " << inside << " inside the exploration volume, "
            << frame.geometry_pixels << " pixels on the arm, render "
            << render_ms << " ms\nwrote " << (out / "cloud.ply").string() << ", depth.png, render.json\n";
}

}  // namespace

void registerRender(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  auto* cmd = app.add_subcommand("render", "render one simulated depth frame of a scene");
  cmd->add_option("--scene", args->scene, "built-in scene name or scene YAML file")->capture_default_str();
  auto* j = cmd->add_option("--joints", args->joints, "joint angles in radians (default: the scene's start)")
                ->expected(1, 16);
  auto* p = cmd->add_option("--pose", args->pose, "camera optical frame in world: x y z qw qx qy qz")
                ->expected(7);
  j->excludes(p);
  cmd->add_flag("--no-noise", args->no_noise, "switch the axial depth noise off");
  cmd->add_flag("--no-arm", args->no_arm, "leave the robot's own links out of the frame (they are rendered "
                "at the joints unless --pose is given)");
  cmd->add_option("--seed", args->seed, "noise seed")->capture_default_str();
  cmd->add_option("--threads", args->threads, "render threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--out", args->out, "output directory")->required();
  cmd->callback([args] { run(*args); });
}

}  // namespace nbv::cli
