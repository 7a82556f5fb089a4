#pragma once
// The engine's part of a run config file (configs/default.yaml lists every parameter with its
// default): the sections seed, map, camera, sampling, evaluation, scoring, planning, stop,
// sensing and learning. A front end adds its own sections (the simulator: noise, oracle, see
// nbv/simulation/run_config.hpp); unknown keys anywhere are errors naming the key. Links only the
// engine (exploration and below), never a simulator.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nbv/core/yaml.hpp"
#include "nbv/exploration/config.hpp"

namespace nbv::io {

/// The engine's top-level keys of a run config, in file order.
const std::vector<std::string>& engineSections();

/// Reads the engine's sections from a run config's top level. `front_end_sections` are the keys
/// the caller reads itself: they are allowed here, any other key is an InputError naming it.
exploration::ExplorationConfig readExplorationConfig(const YamlReader& top,
                                                     const std::vector<std::string>& front_end_sections = {});
/// Parses a file holding only engine sections (e.g. a ROS node's config).
exploration::ExplorationConfig loadExplorationConfig(const std::string& file);

/// Every engine parameter as JSON, one object per section (summary.json "config").
nlohmann::json toJson(const exploration::ExplorationConfig& config);
/// A run config's JSON as YAML, top-level keys in `section_order` (others are left out). Keys
/// whose null means "derive it" are left out, so the file reads back through the same loaders.
std::string toYaml(const nlohmann::json& config, const std::vector<std::string>& section_order);
std::string toYaml(const exploration::ExplorationConfig& config);

}  // namespace nbv::io
