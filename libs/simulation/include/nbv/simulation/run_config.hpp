#pragma once
// The simulator's run config: the engine's sections (nbv/io/engine_config.hpp) plus the
// simulated camera's noise (`noise:`) and the coverage oracle (`oracle:`), in one file.

#include <nlohmann/json.hpp>
#include <string>

#include "nbv/core/config.hpp"
#include "nbv/exploration/config.hpp"
#include "nbv/io/checkpoint.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"
#include "nbv/simulation/coverage_oracle.hpp"

namespace nbv::simulation {

/// Everything `nbv explore` needs besides the scene.
struct RunConfig {
  exploration::ExplorationConfig exploration;
  sensor_sim::DepthNoise noise;          ///< simulated camera noise (section `noise:`)
  bool oracle_enabled = true;            ///< compute observable_known_fraction (section `oracle:`)
  OracleConfig oracle;
  io::CheckpointConfig checkpoint;       ///< how run directories keep their checkpoint (section `checkpoint:`)
};

/// The `oracle:` section: whether the run uses the oracle, then the oracle's own keys. Refers to
/// a RunConfig's fields (the section spans two of them).
struct OracleSection {
  bool& enabled;
  OracleConfig& config;
};
template <class V>
void declare(V& v, OracleSection& s) {
  v("enabled", s.enabled, "compute observable_known_fraction (ground truth; off: faster)");
  declare(v, s.config);
}
constexpr config::ErrorStyle errorStyle(const OracleSection*) { return config::ErrorStyle::KeyPath; }

/// The whole file: the engine's top level, then the simulator's sections.
template <class V>
void declare(V& v, RunConfig& c) {
  declare(v, c.exploration);
  v.section("noise", c.noise);
  OracleSection oracle{c.oracle_enabled, c.oracle};
  v.section("oracle", oracle);
  v.section("checkpoint", c.checkpoint);
}

/// Parses a run config file; sections left out keep their defaults.
RunConfig loadRunConfig(const std::string& file);
/// Same from text (tests); `name` stands in for the file name in messages.
RunConfig parseRunConfig(const std::string& yaml_text, const std::string& name);

/// The effective configuration, every parameter, as JSON (summary.json "config") and YAML.
nlohmann::json toJson(const RunConfig& config);
std::string toYaml(const RunConfig& config);

}  // namespace nbv::simulation
