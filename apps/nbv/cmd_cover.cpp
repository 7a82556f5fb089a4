// `nbv cover`: how few views could cover a scene, from its coverage oracle's poses or from the
// candidates runs sampled (nbv/simulation/view_cover.hpp). Prints the greedy cover and a lower
// bound; --json writes them.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/timer.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/simulation/run_config.hpp"
#include "nbv/simulation/sim_world.hpp"
#include "nbv/simulation/view_cover.hpp"

namespace nbv::cli {

namespace {

struct CoverArgs {
  std::string scene = scene::kDefaultScene;
  std::string config;
  double target = 0.99;
  int poses = 0;
  std::vector<std::string> runs;
  std::string json;
};

/// Appends the camera poses of every candidate a run directory's iteration files record.
void candidateViews(const std::string& dir, int dof, std::vector<simulation::ArmView>& out) {
  namespace fs = std::filesystem;
  const fs::path it = fs::path(dir) / "iterations";
  std::error_code ec;
  if (!fs::is_directory(it, ec)) throw InputError(dir, "--from-runs", "no iterations/ directory: not a run directory");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(it, ec))
    if (e.path().extension() == ".json") files.push_back(e.path());
  if (ec) throw InputError(it.string(), "--from-runs", "cannot list the directory: " + ec.message());
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    std::ifstream in(f);
    nlohmann::json j;
    try {
      in >> j;
      for (const auto& c : j.at("candidates")) {
        const auto& p = c.at("position");
        const auto& q = c.at("quaternion");
        const auto joints = c.at("joints").get<std::vector<double>>();
        if (static_cast<int>(joints.size()) != dof)
          throw InputError(f.string(), "candidates.joints",
                           std::to_string(joints.size()) + " joints; this scene's robot has " + std::to_string(dof));
        const Vec3 position(p.at(0), p.at(1), p.at(2));
        const Quat rotation(q.at(0).get<double>(), q.at(1), q.at(2), q.at(3));
        const bool finite = position.allFinite() && rotation.coeffs().allFinite() &&
                            std::all_of(joints.begin(), joints.end(), [](double x) { return std::isfinite(x); });
        if (!finite || rotation.norm() < 1e-6)
          throw InputError(f.string(), "candidates", "a candidate's position, quaternion or joints are not finite, or its quaternion is zero");
        simulation::ArmView v;
        v.T_W_C = makeIsometry(position, rotation.normalized());
        v.q = Eigen::Map<const VectorX>(joints.data(), dof);
        out.push_back(std::move(v));
      }
    } catch (const nlohmann::json::exception& e) {
      throw InputError(f.string(), "candidates", std::string("cannot read the candidates' poses: ") + e.what());
    }
  }
}

void run(const CoverArgs& a) {
  if (!(a.target > 0 && a.target <= 1)) throw InputError("", "--target", "must be in (0, 1], got " + std::to_string(a.target));
  simulation::RunConfig config =
      a.config.empty() ? simulation::parseRunConfig("", "defaults") : simulation::loadRunConfig(a.config);
  if (a.poses > 0) {
    config.oracle.n_poses = a.poses;
    config.oracle.max_attempts = std::max(config.oracle.max_attempts, 50 * a.poses);
    config.oracle.validate("--poses");
  }
  const simulation::SimWorld world(a.scene, config);
  std::vector<simulation::ArmView> pool;
  for (const std::string& dir : a.runs) candidateViews(dir, world.robot().dof(), pool);
  if (!a.runs.empty()) std::cout << pool.size() << " candidate views from " << a.runs.size() << " run(s)\n";
  Stopwatch sw;
  const simulation::ViewCover c = simulation::sceneViewCover(world, a.target, pool);

  char line[160];
  std::cout << "scene " << world.scene().name << ": " << c.observable << " observable voxels, " << c.poses
            << " oracle poses\n";
  std::snprintf(line, sizeof line, "start frame: %.2f %% of the observable voxels\n", 100 * c.start_fraction);
  std::cout << line;
  for (std::size_t k = 0; k < c.chosen.size(); ++k) {
    std::snprintf(line, sizeof line, "  view %zu: %s %zu, %.2f %%\n", k + 1, pool.empty() ? "oracle pose" : "candidate",
                  c.chosen[k], 100 * c.fraction[k]);
    std::cout << line;
  }
  if (c.greedy_views < 0) {
    std::snprintf(line, sizeof line, "the views together never reach %.2f %%\n", 100 * a.target);
    std::cout << line;
  } else {
    std::snprintf(line, sizeof line, "%.2f %% takes at most %d views after the start frame (greedy) and at least %d (%.1f s)\n",
                  100 * a.target, c.greedy_views, c.lower_bound, sw.elapsedS());
    std::cout << line;
  }
  if (!a.json.empty()) {
    nlohmann::json j;
    j["scene"] = world.scene().name;
    j["target"] = a.target;
    j["observable_voxels"] = c.observable;
    j["oracle_poses"] = c.poses;
    j["start_fraction"] = c.start_fraction;
    j["chosen_poses"] = c.chosen;
    j["fraction_after_view"] = c.fraction;
    j["greedy_views"] = c.greedy_views < 0 ? nlohmann::json() : nlohmann::json(c.greedy_views);
    j["lower_bound_views"] = c.lower_bound < 0 ? nlohmann::json() : nlohmann::json(c.lower_bound);
    std::ofstream f(a.json);
    if (!(f << j.dump(2) << "\n")) throw InputError(a.json, "--json", "cannot write the file");
  }
}

}  // namespace

void registerCover(CLI::App& app) {
  auto args = std::make_shared<CoverArgs>();
  auto* cmd = app.add_subcommand("cover", "how few views could cover a scene: a set cover over its coverage oracle's poses");
  cmd->add_option("--scene", args->scene, "built-in scene name or scene YAML file")->capture_default_str();
  cmd->add_option("--config", args->config, "run config YAML (its camera, map and oracle sections count)");
  cmd->add_option("--target", args->target, "fraction of the observable voxels to cover")->capture_default_str();
  cmd->add_option("--poses", args->poses,
                  "views to choose from: the oracle's n_poses for this cover (0: the config's); more poses "
                  "also see more, so the cover counts over that oracle's observable voxels");
  cmd->add_option("--from-runs", args->runs,
                  "choose from the candidates these run directories sampled (instead of the oracle's poses)");
  cmd->add_option("--json", args->json, "also write the cover to this JSON file");
  cmd->callback([args] { run(*args); });
}

}  // namespace nbv::cli
