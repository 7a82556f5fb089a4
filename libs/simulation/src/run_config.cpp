#include "nbv/simulation/run_config.hpp"

#include "nbv/io/engine_config.hpp"

namespace nbv::simulation {

RunConfig loadRunConfig(const std::string& file) { return config::load<RunConfig>(YamlReader::fromFile(file)); }

RunConfig parseRunConfig(const std::string& yaml_text, const std::string& name) {
  return config::load<RunConfig>(YamlReader::fromString(yaml_text, name));
}

nlohmann::json toJson(const RunConfig& c) { return io::configToJson(c); }

std::string toYaml(const RunConfig& c) { return io::configToYaml(c); }

}  // namespace nbv::simulation
