// `nbv generate-scene`: a seeded random clutter scene as a scene file (scene::generateClutterScene).
#include <cstdio>
#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "nbv/core/error.hpp"
#include "nbv/scene/generate.hpp"
#include "nbv/scene/scene.hpp"

namespace nbv::cli {

void registerGenerateScene(CLI::App& app) {
  auto* cmd = app.add_subcommand("generate-scene", "write a seeded random clutter scene (objects on a table) as a scene file");
  struct Options {
    std::uint64_t seed = 1;
    int objects = 8;
    bool no_meshes = false;
    std::string layout = "table";
    std::string walls = "auto";
    std::string out;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--seed", o->seed, "random seed (the same seed gives the same file)");
  cmd->add_option("--objects", o->objects, "objects on the table (1-30; room: 1-80)")->capture_default_str();
  cmd->add_option("--layout", o->layout,
                  "table (one table, 1 x 1.2 x 1 m volume), room (five tables, 4 x 3 x 1.7 m) or open (a real cell: "
                  "objects on a table or the floor, the walls 3-6 m away or none, beyond the filter volume)")
      ->check(CLI::IsMember({"table", "room", "open"}))
      ->capture_default_str();
  cmd->add_option("--walls", o->walls,
                  "open layout: auto (from the seed: none or far), far (3-6 m), none, or near (the same scene with "
                  "its walls inside the filter volume)")
      ->check(CLI::IsMember({"auto", "far", "none", "near"}))
      ->capture_default_str();
  cmd->add_flag("--no-meshes", o->no_meshes, "primitives only (no bottle mesh)");
  cmd->add_option("--out", o->out, "scene YAML to write")->required();
  cmd->callback([o] {
    try {
      scene::ClutterOptions opts;
      opts.objects = o->objects;
      opts.meshes = !o->no_meshes;
      opts.layout = o->layout == "room"   ? scene::ClutterLayout::Room
                    : o->layout == "open" ? scene::ClutterLayout::Open
                                          : scene::ClutterLayout::Table;
      if (o->walls != "auto" && o->layout != "open")
        throw InputError("", "--walls", "only the open layout has walls to choose, got --layout " + o->layout);
      opts.walls = o->walls == "far"    ? scene::OpenWalls::Far
                   : o->walls == "none" ? scene::OpenWalls::None
                   : o->walls == "near" ? scene::OpenWalls::Near
                                        : scene::OpenWalls::Auto;
      const std::string text = scene::generateClutterScene(o->seed, opts);
      std::ofstream f(o->out);
      if (!(f << text) || !(f.flush())) throw InputError(o->out, "", "cannot write the scene file");
      f.close();
      const scene::Scene s = scene::loadScene(o->out);  // the file must read back through the loader
      std::printf("wrote %s (%zu triangles)\n", o->out.c_str(), s.triangleCount());
    } catch (const InputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      throw CLI::RuntimeError(kBadInput);
    }
  });
}

}  // namespace nbv::cli
