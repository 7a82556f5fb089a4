#include "nbv/exploration/config.hpp"

namespace nbv::exploration {

StopConfig loadStopConfig(const YamlReader& r) {
  r.rejectUnknownKeys({"score_threshold", "max_iterations", "max_plan_attempts", "stall_iterations", "stall_fraction",
                       "visit_final_view"});
  StopConfig c;
  c.score_threshold = r.get("score_threshold", c.score_threshold);
  c.max_iterations = r.get("max_iterations", c.max_iterations);
  c.max_plan_attempts = r.get("max_plan_attempts", c.max_plan_attempts);
  c.stall_iterations = r.get("stall_iterations", c.stall_iterations);
  c.stall_fraction = r.get("stall_fraction", c.stall_fraction);
  c.visit_final_view = r.get("visit_final_view", c.visit_final_view);
  if (c.stall_iterations < 0) r.fail("stall_iterations", "must not be negative");
  if (c.stall_fraction < 0 || c.stall_fraction > 1) r.fail("stall_fraction", "must be in [0, 1]");
  if (c.score_threshold < 0 || c.score_threshold > 1) r.fail("score_threshold", "must be in [0, 1]");
  if (c.max_iterations < 1) r.fail("max_iterations", "must be at least 1");
  if (c.max_plan_attempts < 1) r.fail("max_plan_attempts", "must be at least 1");
  return c;
}

SensingConfig loadSensingConfig(const YamlReader& r) {
  r.rejectUnknownKeys({"step_distance_m", "step_angle_deg", "sense_while_moving"});
  SensingConfig c;
  c.step_distance_m = r.get("step_distance_m", c.step_distance_m);
  c.step_angle_deg = r.get("step_angle_deg", c.step_angle_deg);
  c.sense_while_moving = r.get("sense_while_moving", c.sense_while_moving);
  if (c.step_distance_m <= 0) r.fail("step_distance_m", "must be positive");
  if (c.step_angle_deg <= 0) r.fail("step_angle_deg", "must be positive");
  return c;
}

}  // namespace nbv::exploration
