// nbv_explorer: the exploration engine as a ROS 1 node (docs/ROS.md).
#include <ros/ros.h>

#include <cstring>
#include <iostream>

#include "explorer_node.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/exit_status.hpp"
#include "nbv/robot_meshes/robot_meshes.hpp"

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--version") == 0) {
    // Without a master: what the link-line test runs to prove the binary loads.
    std::cout << "nbv_explorer " << NBV_EXPLORER_VERSION << "\n";
    return 0;
  }
  ros::init(argc, argv, "nbv_explorer");
  nbv::robot_meshes::install();  // a real arm's URDF describes its collision geometry as meshes
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<nbv::ros_node::ExplorerNode> node;
  const int status = nbv::runReportingErrors(
      [&] {
        node = std::make_unique<nbv::ros_node::ExplorerNode>(nh, pnh, nbv::ros_node::readParams(pnh));
        return 0;
      },
      [](const char* what) { ROS_FATAL("nbv_explorer: %s", what); });
  if (!node) return status;
  // Services, subscriptions and tf on their own threads; the action's goals on the server's.
  ros::AsyncSpinner spinner(4);
  spinner.start();
  ros::waitForShutdown();
  return 0;
}
