// The node's ROS 2 parameters mapped onto its own declarations: a parameter named after one of
// the command line's options (`world_frame` is --world-frame, `depth_image` is --depth-image) is
// that option; every other is a key of the engine's config (`camera.max_range_m`), read through
// the config's declarations (nbv/io/engine_config.hpp) like the --config file. No second list of
// keys: an unknown one is refused by the engine config's reader, naming where it was given.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "nbv/ros2/ros_arguments.hpp"

namespace nbv::ros2 {

// The parameters that name an option of `app`, as arguments for it, except those `args` already
// give (the command line wins); the rest go to `engine`. InputError naming the parameter's source
// for a value the option cannot take (a list for a single value, a map).
std::vector<std::string> optionArguments(CLI::App& app, const std::vector<Parameter>& params,
                                         const std::vector<std::string>& args, std::vector<Parameter>& engine);

}  // namespace nbv::ros2
