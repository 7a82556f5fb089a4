// io::parseRunConfig on arbitrary text. Property: a config that parses writes out (toYaml) to text
// that parses again to the same config (toJson equal); a failure there aborts.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_util.hpp"
#include "nbv/core/error.hpp"
#include "nbv/io/run_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  nbv::io::RunConfig config;
  try {
    config = nbv::io::parseRunConfig(text, "fuzz.yaml");
  } catch (const nbv::InputError& e) {
    nbv::fuzz::rejected(e);
    return 0;
  }
  const std::string yaml = nbv::io::toYaml(config);
  nbv::io::RunConfig again;
  try {
    again = nbv::io::parseRunConfig(yaml, "roundtrip.yaml");
  } catch (const nbv::InputError& e) {
    std::fprintf(stderr, "toYaml output does not parse: %s\n%s\n", e.what(), yaml.c_str());
    std::abort();
  }
  if (nbv::io::toJson(config) != nbv::io::toJson(again)) {
    std::fprintf(stderr, "round trip changed the config:\n%s\n%s\n", nbv::io::toJson(config).dump().c_str(),
                 nbv::io::toJson(again).dump().c_str());
    std::abort();
  }
  return 0;
}
