#include "nbv/simulation/run_config.hpp"

#include <yaml-cpp/yaml.h>

#include "nbv/io/engine_config.hpp"

namespace nbv::simulation {
namespace {

const std::vector<std::string> kSimSections = {"noise", "oracle"};

RunConfig parse(const YamlReader& r) {
  RunConfig c;
  c.exploration = io::readExplorationConfig(r, kSimSections);
  if (auto s = r.optionalChild("noise")) c.noise = sensor_sim::loadDepthNoise(*s);
  if (auto s = r.optionalChild("oracle")) {
    // `enabled` belongs to the run, the rest to the oracle itself.
    c.oracle_enabled = s->get("enabled", c.oracle_enabled);
    YAML::Node rest = YAML::Clone(s->node());
    rest.remove("enabled");
    c.oracle = loadOracleConfig(YamlReader(rest, s->file(), s->path()));
  }
  return c;
}

}  // namespace

RunConfig loadRunConfig(const std::string& file) { return parse(YamlReader::fromFile(file)); }

RunConfig parseRunConfig(const std::string& yaml_text, const std::string& name) {
  return parse(YamlReader::fromString(yaml_text, name));
}

nlohmann::json toJson(const RunConfig& c) {
  nlohmann::json j = io::toJson(c.exploration);
  j["noise"] = {{"enabled", c.noise.enabled}, {"a_m", c.noise.a_m}, {"b_per_m", c.noise.b_per_m}, {"c_m", c.noise.c_m}};
  j["oracle"] = {{"enabled", c.oracle_enabled},
                 {"n_poses", c.oracle.n_poses},
                 {"max_attempts", c.oracle.max_attempts},
                 {"min_reach_m", c.oracle.min_reach_m},
                 {"front_hemisphere", c.oracle.front_hemisphere},
                 {"seed", c.oracle.seed}};
  return j;
}

std::string toYaml(const RunConfig& c) {
  std::vector<std::string> order = io::engineSections();
  order.insert(order.end(), kSimSections.begin(), kSimSections.end());
  return io::toYaml(toJson(c), order);
}

}  // namespace nbv::simulation
