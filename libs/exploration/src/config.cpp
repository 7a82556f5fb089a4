#include "nbv/exploration/config.hpp"

namespace nbv::exploration {

void StopConfig::validate(const std::string& where) const { config::validate(*this, where); }
void SensingConfig::validate(const std::string& where) const { config::validate(*this, where); }
void ExplorationConfig::validate(const std::string& where) const { config::validate(*this, where); }

StopConfig loadStopConfig(const YamlReader& r) { return config::load<StopConfig>(r); }
SensingConfig loadSensingConfig(const YamlReader& r) { return config::load<SensingConfig>(r); }

}  // namespace nbv::exploration
