// What nbv_ros2's services share with the exploration: the explorer they reach, guarded.
#pragma once

#include <functional>
#include <memory>
#include <mutex>

#include "nbv/exploration/explorer.hpp"
#include "nbv/robot/robot_model.hpp"

namespace nbv::ros2 {

// The loop holds the mutex except between iterations; a service takes it for its call.
struct Shared {
  std::mutex mutex;
  exploration::Explorer* explorer = nullptr;
  const robot::RobotModel* robot = nullptr;  // set with explorer
  bool started = false;                      // its first frame is in the map
  bool exploring = false;                    // a run is under way (no reset meanwhile)
  // The explorer when the node owns it (an Explore goal's, or a fresh one after reset), and how a
  // new one is made from a config (set once the robot is known).
  std::unique_ptr<exploration::Explorer> owned;
  std::function<std::unique_ptr<exploration::Explorer>(const exploration::ExplorationConfig&)> make;
};

}  // namespace nbv::ros2
