// The planning configs' validation and loader, from their declarations (nbv/core/config.hpp).
#include "nbv/planning/motion_planner.hpp"

namespace nbv::planning {

void CameraLineConfig::validate(const std::string& where) const { config::validate(*this, where); }
void CollisionConfig::validate(const std::string& where) const { config::validate(*this, where); }
void PlannerConfig::validate(const std::string& where) const { config::validate(*this, where); }

PlannerConfig loadPlannerConfig(const YamlReader& r) { return config::load<PlannerConfig>(r); }

}  // namespace nbv::planning
