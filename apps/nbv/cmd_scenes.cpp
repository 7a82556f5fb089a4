// `nbv scenes`: the built-in scenes with their exploration volume, size and file.
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "nbv/scene/scene.hpp"

namespace nbv::cli {

void registerScenes(CLI::App& app) {
  auto* cmd = app.add_subcommand("scenes", "list the built-in scenes (exploration volume, triangles, file)");
  cmd->callback([] {
    const auto names = scene::builtinSceneNames();
    if (names.empty()) {
      std::cerr << "no built-in scenes found (is NBV_DATA_DIR set correctly?)\n";
      throw CLI::RuntimeError(kRunFailed);
    }
    std::printf("%-18s %12s %10s  %s\n", "scene", "volume_m3", "triangles", "file");
    for (const auto& n : names) {
      const scene::Scene s = scene::loadScene(n);
      std::printf("%-18s %12.3f %10zu  %s%s\n", n.c_str(), s.exploration_volume.volume(), s.triangleCount(),
                  s.file.c_str(), n == scene::kDefaultScene ? "  (default)" : "");
    }
  });
}

}  // namespace nbv::cli
