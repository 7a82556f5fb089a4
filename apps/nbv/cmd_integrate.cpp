// `nbv integrate`: builds a map from recorded scans (the cloud.ply and render.json of `nbv
// render`, or any PLY with its sensor origin) and saves it; the reference a map built through
// another front end (the Python module) is compared with. Wiring only.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/point_cloud.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/simulation/run_config.hpp"

namespace nbv::cli {
namespace {

struct IntegrateOptions {
  std::string scene = scene::kDefaultScene;
  std::vector<std::string> renders;
  std::string config;
  std::string out;
};

/// The optical centre `nbv render` wrote to DIR/render.json (T_W_C.position).
Vec3 renderOrigin(const std::filesystem::path& dir) {
  const std::string file = (dir / "render.json").string();
  std::ifstream in(file);
  if (!in) throw InputError(file, "", "cannot open");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("T_W_C") || !j["T_W_C"].contains("position") ||
      j["T_W_C"]["position"].size() != 3)
    throw InputError(file, "T_W_C.position", "missing or not three numbers");
  const auto& p = j["T_W_C"]["position"];
  return Vec3(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
}

void run(const IntegrateOptions& o) {
  const scene::Scene sc = scene::loadScene(o.scene);
  const simulation::RunConfig rc =
      o.config.empty() ? simulation::parseRunConfig("", "defaults") : simulation::loadRunConfig(o.config);
  const auto map = map::makeOccupancyMap(rc.exploration.map, sc.exploration_volume);
  for (const std::string& dir : o.renders) {
    PointCloud cloud;
    cloud.points_W = readPlyPoints((std::filesystem::path(dir) / "cloud.ply").string());
    cloud.origin_W = renderOrigin(dir);
    map->integrate(cloud);
  }
  map->save(o.out);
  const map::VolumeStats s = map->stats();
  std::cout << "integrated " << o.renders.size() << " scans: " << s.free << " free, " << s.occupied
            << " occupied, " << s.unknown << " unknown voxels; wrote " << o.out << "\n";
}

}  // namespace

void registerIntegrate(CLI::App& app) {
  auto opts = std::make_shared<IntegrateOptions>();
  CLI::App* cmd = app.add_subcommand("integrate", "build a map from recorded scans (nbv render directories) and save it");
  cmd->add_option("--scene", opts->scene, "built-in scene name or scene file (its exploration volume)")->capture_default_str();
  cmd->add_option("--render", opts->renders, "an `nbv render --out` directory (cloud.ply, render.json); repeat, in order")
      ->required();
  cmd->add_option("--config", opts->config, "run config; its map section is used");
  cmd->add_option("--out", opts->out, "map file to write (.bt or .ot)")->required();
  cmd->callback([opts] { run(*opts); });
}

}  // namespace nbv::cli
