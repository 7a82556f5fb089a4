// ROS 2's command line and parameter files as the node reads them (ros_arguments.hpp) and the
// names they resolve to (NodeNames, graph.hpp): no DDS, no process; milliseconds.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "nbv/core/error.hpp"
#include "nbv/ros2/graph.hpp"
#include "nbv/ros2/ros_arguments.hpp"

namespace {

using nbv::ros2::NodeNames;
using nbv::ros2::RosArguments;

TEST(Ros2Arguments, RosArgsSectionsAreTakenOutAndTheRestKeepsItsOrder) {
  std::vector<std::string> args = {"--config", "a.yaml", "--ros-args", "-r", "__ns:=/cell_1", "-r", "__node:=explorer",
                                   "-r", "cloud:=/camera/points", "-p", "seed:=3", "--params-file", "p.yaml", "--",
                                   "--run-dir", "out", "--ros-args", "--remap", "~/octomap:=/map"};
  const RosArguments ros = nbv::ros2::takeRosArguments(args);
  EXPECT_EQ(args, (std::vector<std::string>{"--config", "a.yaml", "--run-dir", "out"}));
  EXPECT_EQ(ros.names.ns, "/cell_1");
  EXPECT_EQ(ros.names.name, "explorer");
  ASSERT_EQ(ros.names.remaps.size(), 2u);
  EXPECT_EQ(ros.names.remaps[0], (std::pair<std::string, std::string>{"cloud", "/camera/points"}));
  EXPECT_EQ(ros.params, (std::vector<std::pair<std::string, std::string>>{{"seed", "3"}}));
  EXPECT_EQ(ros.params_files, (std::vector<std::string>{"p.yaml"}));
}

TEST(Ros2Arguments, WhatTheNodeDoesNotUnderstandIsRefusedByName) {
  auto refused = [](std::vector<std::string> args, const std::string& named) {
    try {
      nbv::ros2::takeRosArguments(args);
      ADD_FAILURE() << "accepted: " << named;
    } catch (const nbv::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(named), std::string::npos) << e.what();
    }
  };
  refused({"--ros-args", "--log-level", "debug"}, "--log-level");
  refused({"--ros-args", "-r", "cloud=/x"}, "cloud=/x");
  refused({"--ros-args", "-p"}, "-p");
  refused({"--ros-args", "-r", "__ns:=cell"}, "cell");
  refused({"--ros-args", "-r", "__node:=9lives"}, "9lives");
}

TEST(Ros2Arguments, NamesResolveAsRclDoesAndTheDefaultsChangeNothing) {
  const NodeNames defaults;
  for (const auto& t : nbv::ros2::explorerTopics()) EXPECT_EQ(defaults.resolve(t.ros_name), t.ros_name);
  EXPECT_EQ(defaults.resolve("/nbv_explorer/save_map"), "/nbv_explorer/save_map");
  NodeNames n;
  n.ns = "/cell_1";
  n.name = "explorer";
  n.remaps = {{"cloud", "/camera/points"}, {"/cell_1/cloud", "/never"}, {"~/octomap", "map"}};
  EXPECT_EQ(n.resolve("/cloud"), "/camera/points");  // the first rule that matches wins
  EXPECT_EQ(n.resolve("/nbv_explorer/octomap"), "/cell_1/map");
  EXPECT_EQ(n.resolve("/nbv_explorer/capture"), "/cell_1/explorer/capture");
  EXPECT_EQ(n.resolve("/joint_states"), "/cell_1/joint_states");
  EXPECT_EQ(n.resolve("/tf"), "/tf");
  EXPECT_EQ(n.resolve("/tf_static"), "/tf_static");
}

TEST(Ros2Arguments, ParameterFilesGiveThisNodesEntriesAsDottedNames) {
  const std::string file = testing::TempDir() + "/nbv_ros2_params.yaml";
  std::ofstream(file) << "/**:\n  ros__parameters:\n    depth_image: true\n"
                         "/cell_1/explorer:\n  ros__parameters:\n    stop: {max_iterations: 2}\n"
                         "explorer_2:\n  ros__parameters:\n    seed: 9\n";
  RosArguments ros;
  ros.names.ns = "/cell_1";
  ros.names.name = "explorer";
  ros.params_files = {file};
  ros.params = {{"seed", "4"}};
  const std::vector<nbv::ros2::Parameter> p = nbv::ros2::nodeParameters(ros);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].name, "depth_image");
  EXPECT_EQ(p[1].name, "stop.max_iterations");
  EXPECT_EQ(p[1].value, "2");
  EXPECT_EQ(p[1].source, file);
  EXPECT_EQ(p[2].name, "seed");
  EXPECT_EQ(nbv::ros2::parametersAsYaml({p[1], p[2]}, "stop: {score_threshold: 0.01}\n"),
            "stop: {score_threshold: 0.01, max_iterations: 2}\nseed: 4");

  std::ofstream(file) << "explorer:\n  parameters:\n    seed: 1\n";
  try {
    nbv::ros2::nodeParameters(ros);
    ADD_FAILURE() << "a node entry without ros__parameters was accepted";
  } catch (const nbv::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("explorer.parameters"), std::string::npos) << e.what();
  }
  std::remove(file.c_str());
}

}  // namespace
