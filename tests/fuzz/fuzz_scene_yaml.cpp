// scene::loadScene on an arbitrary scene file. The file sits next to a link to the project's
// meshes/ so the seeds' relative mesh paths resolve and the mesh and robot readers are reached.
#include <system_error>

#include "fuzz_util.hpp"
#include "nbv/core/error.hpp"
#include "nbv/scene/scene.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  nbv::fuzz::useSourceData();
  std::error_code ec;
  std::filesystem::create_directory_symlink(std::filesystem::path(NBV_SOURCE_DIR) / "scenes" / "meshes",
                                            nbv::fuzz::workDir("scene_yaml") / "meshes", ec);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = nbv::fuzz::workDir("scene_yaml") / "scene.yaml";
  nbv::fuzz::writeFile(file, data, size);
  try {
    (void)nbv::scene::loadScene(file.string());
  } catch (const nbv::InputError& e) {
    nbv::fuzz::rejected(e);
  }
  return 0;
}
