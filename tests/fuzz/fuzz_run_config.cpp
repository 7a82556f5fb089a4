// simulation::parseRunConfig on arbitrary text. Property: a config that parses writes out (toYaml) to text
// that parses again to the same config (toJson equal); a failure there aborts.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_util.hpp"
#include "nbv/core/error.hpp"
#include "nbv/simulation/run_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  nbv::simulation::RunConfig config;
  try {
    config = nbv::simulation::parseRunConfig(text, "fuzz.yaml");
  } catch (const nbv::InputError& e) {
    nbv::fuzz::rejected(e);
    return 0;
  }
  const std::string yaml = nbv::simulation::toYaml(config);
  nbv::simulation::RunConfig again;
  try {
    again = nbv::simulation::parseRunConfig(yaml, "roundtrip.yaml");
  } catch (const nbv::InputError& e) {
    std::fprintf(stderr, "toYaml output does not parse: %s\n%s\n", e.what(), yaml.c_str());
    std::abort();
  }
  if (nbv::simulation::toJson(config) != nbv::simulation::toJson(again)) {
    std::fprintf(stderr, "round trip changed the config:\n%s\n%s\n", nbv::simulation::toJson(config).dump().c_str(),
                 nbv::simulation::toJson(again).dump().c_str());
    std::abort();
  }
  return 0;
}
