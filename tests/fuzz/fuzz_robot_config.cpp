// robot::loadRobotConfig on an arbitrary robot YAML (beside a link to robots/, so `urdf:
// ur10e.urdf` resolves), then RobotModel on what loads: the URDF chain, the links it names, the
// analytic-IK check against the chain. Seeds are the project's robot files.
#include <string>

#include "fuzz_util.hpp"
#include "nbv/core/error.hpp"
#include "nbv/robot/robot_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  const fs::path& dir = nbv::fuzz::workDir("robot_config");
  static const bool linked = [&] {
    std::error_code ec;
    fs::create_symlink(fs::path(NBV_SOURCE_DIR) / "robots" / "ur10e.urdf", dir / "ur10e.urdf", ec);
    return true;
  }();
  (void)linked;
  const fs::path file = dir / "robot.yaml";
  nbv::fuzz::writeFile(file, data, size);
  try {
    const nbv::robot::RobotConfig config = nbv::robot::loadRobotConfig(file.string());
    const nbv::robot::RobotModel model(config, nbv::Isometry3::Identity());
    (void)model.dof();
  } catch (const nbv::InputError& e) {
    nbv::fuzz::rejected(e);
  }
  return 0;
}
