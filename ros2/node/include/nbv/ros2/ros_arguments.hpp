// ROS 2's command line and parameter files for a node with no rcl (docs/ROS2.md "Parameters and
// remapping"): the `--ros-args ... [--]` sections rcl reads (remapping rules, the node's name and
// namespace, parameters and parameter files), and the parameter file format
// (`<node>: ros__parameters: {...}`, rcl_yaml_param_parser's), as plain values for the node to map
// onto its own declarations.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "nbv/ros2/graph.hpp"

namespace nbv::ros2 {

struct RosArguments {
  NodeNames names;                  // -r __node:=, -r __ns:=, -r from:=to
  std::vector<std::string> params_files;                     // --params-file FILE, in order
  std::vector<std::pair<std::string, std::string>> params;  // -p name:=value (value as YAML)
};

// Takes every `--ros-args ... [--]` section out of `args` (argv without the program), leaving the
// program's own arguments in order. Understood, as rcl spells them: `-r`/`--remap from:=to`,
// `-p`/`--param name:=value`, `--params-file FILE`. InputError naming the argument for anything
// else in a section, a rule without ":=", or a bad node name or namespace.
RosArguments takeRosArguments(std::vector<std::string>& args);

// One parameter: its dotted name, its value as YAML text and where it was given (the file, or
// "-p name:=value").
struct Parameter {
  std::string name, value, source;
};

// The node's parameters: each file's entries for this node (keys `name`, `/ns/name`, `/**` and
// `/**/name`, as rcl matches them), in file order, then the -p ones; a nested map under
// ros__parameters becomes dotted names (`camera: {fx: 1}` is `camera.fx`). InputError naming the
// file and key for a file that is not a map of node names, a node entry with a key other than
// ros__parameters, or an entry matching this node whose ros__parameters is not a map.
std::vector<Parameter> nodeParameters(const RosArguments& ros);

// The parameters as one nested YAML map (`camera.fx` -> camera: {fx: ...}), later ones over earlier
// ones, merged over `base_yaml` (the config file's text; empty = none).
std::string parametersAsYaml(const std::vector<Parameter>& params, const std::string& base_yaml = "");

}  // namespace nbv::ros2
