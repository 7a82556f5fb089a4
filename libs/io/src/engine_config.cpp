#include "nbv/io/engine_config.hpp"

#include <yaml-cpp/yaml.h>

#include <sstream>

namespace nbv::io {
using nlohmann::json;

namespace {

const std::vector<std::string> kSections = {"seed",     "map",  "camera",  "sampling", "evaluation",
                                            "scoring",  "planning", "stop", "sensing", "learning"};

exploration::ExplorationConfig parse(const YamlReader& r, const std::vector<std::string>& front_end_sections) {
  std::vector<std::string> allowed = kSections;
  allowed.insert(allowed.end(), front_end_sections.begin(), front_end_sections.end());
  r.rejectUnknownKeys(allowed);
  exploration::ExplorationConfig e;
  e.seed = r.get<std::uint64_t>("seed", e.seed);
  if (auto s = r.optionalChild("map")) e.map = map::loadMapConfig(*s);
  if (auto s = r.optionalChild("camera")) e.camera = sensor::loadIntrinsics(*s);
  if (auto s = r.optionalChild("sampling")) e.sampling = views::loadSamplingConfig(*s);
  if (auto s = r.optionalChild("evaluation")) e.evaluation = evaluation::loadEvaluationConfig(*s);
  if (auto s = r.optionalChild("scoring")) e.scoring = scoring::loadScoringConfig(*s);
  if (auto s = r.optionalChild("planning")) e.planning = planning::loadPlannerConfig(*s);
  if (auto s = r.optionalChild("stop")) e.stop = exploration::loadStopConfig(*s);
  if (auto s = r.optionalChild("sensing")) e.sensing = exploration::loadSensingConfig(*s);
  if (auto s = r.optionalChild("learning")) e.learning = scoring::loadVisibilityLearningConfig(*s);
  return e;
}

json vec3(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
template <typename T>
json opt(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}
json opt(const std::optional<Vec3>& v) { return v ? vec3(*v) : json(nullptr); }

void emit(YAML::Emitter& out, const json& j) {
  if (j.is_object()) {
    out << YAML::BeginMap;
    for (auto it = j.begin(); it != j.end(); ++it) {
      out << YAML::Key << it.key() << YAML::Value;
      emit(out, it.value());
    }
    out << YAML::EndMap;
  } else if (j.is_array()) {
    out << YAML::Flow << YAML::BeginSeq;
    for (const auto& v : j) emit(out, v);
    out << YAML::EndSeq;
  } else if (j.is_null()) {
    out << YAML::Null;
  } else if (j.is_boolean()) {
    out << j.get<bool>();
  } else if (j.is_number_unsigned()) {
    out << j.get<std::uint64_t>();
  } else if (j.is_number_integer()) {
    out << j.get<std::int64_t>();
  } else if (j.is_number_float()) {
    out << j.dump();  // nlohmann prints the shortest text that reads back to the same double
  } else {
    out << j.get<std::string>();
  }
}

}  // namespace

const std::vector<std::string>& engineSections() { return kSections; }

exploration::ExplorationConfig readExplorationConfig(const YamlReader& top,
                                                     const std::vector<std::string>& front_end_sections) {
  return parse(top, front_end_sections);
}

exploration::ExplorationConfig loadExplorationConfig(const std::string& file) {
  return parse(YamlReader::fromFile(file), {});
}

json toJson(const exploration::ExplorationConfig& e) {
  const auto& m = e.map;
  const auto& cam = e.camera;
  const auto& s = e.sampling;
  const auto& p = e.planning;
  json j;
  j["seed"] = e.seed;
  j["map"] = {{"backend", m.backend},
              {"resolution_m", m.resolution_m},
              {"filter_scale", m.filter_scale},
              {"prob_hit", m.prob_hit},
              {"prob_miss", m.prob_miss},
              {"clamp_min", m.clamp_min},
              {"clamp_max", m.clamp_max},
              {"occupancy_threshold", m.occupancy_threshold},
              {"max_range_m", opt(m.max_range_m)},
              {"absurd_range_m", m.absurd_range_m},
              {"threads", m.threads}};
  j["camera"] = {{"width", cam.width},          {"height", cam.height},          {"fx", cam.fx},
                 {"fy", cam.fy},                {"cx", cam.cx},                  {"cy", cam.cy},
                 {"min_range_m", cam.min_range_m}, {"max_range_m", cam.max_range_m}};
  j["sampling"] = {{"n_candidates", s.n_candidates},
                   {"max_attempts_per_candidate", s.max_attempts_per_candidate},
                   {"front_hemisphere", s.front_hemisphere},
                   {"front_direction_W", opt(s.front_direction_W)},
                   {"shoulder_offset_B", vec3(s.shoulder_offset_B)},
                   {"min_reach_m", s.min_reach_m},
                   {"max_reach_m", opt(s.max_reach_m)},
                   {"min_height_m", s.min_height_m},
                   {"min_distance_to_target_m", opt(s.min_distance_to_target_m)},
                   {"ik_max_restarts", s.ik_max_restarts},
                   {"threads", s.threads}};
  j["evaluation"] = {{"type", e.evaluation.type}, {"pixel_stride", e.evaluation.pixel_stride},
                     {"threads", e.evaluation.threads}};
  j["scoring"] = {{"type", e.scoring.type}, {"w", e.scoring.w}, {"travel_cost_per_m", e.scoring.travel_cost_per_m}};
  j["planning"] = {{"time_limit_s", p.time_limit_s},
                   {"range_rad", p.range_rad},
                   {"validity_resolution", p.validity_resolution},
                   {"interpolation_step_rad", p.interpolation_step_rad},
                   {"simplify", p.simplify},
                   {"planner", p.planner},
                   {"try_direct", p.try_direct},
                   {"shortcut_rounds_max", p.shortcut_rounds_max},
                   {"shortcut_tolerance", p.shortcut_tolerance},
                   {"shortcut_time_limit_s", p.shortcut_time_limit_s},
                   {"camera_line", p.camera_line.enabled},
                   {"camera_line_step_m", p.camera_line.step_m},
                   {"camera_line_step_rad", p.camera_line.step_rad},
                   {"camera_line_max_joint_step_rad", p.camera_line.max_joint_step_rad},
                   {"camera_line_around_base", p.camera_line.around_base},
                   {"padding_m", p.collision.padding_m},
                   {"unknown_is_obstacle", p.collision.unknown_is_obstacle},
                   {"backend", p.collision.backend},
                   {"self_padding_m", p.collision.self_padding_m},
                   {"mounting_plane", p.collision.mounting_plane}};
  j["stop"] = {{"score_threshold", e.stop.score_threshold},
               {"max_iterations", e.stop.max_iterations},
               {"max_plan_attempts", e.stop.max_plan_attempts},
               {"stall_iterations", e.stop.stall_iterations},
               {"stall_fraction", e.stop.stall_fraction},
               {"visit_final_view", e.stop.visit_final_view}};
  j["sensing"] = {{"step_distance_m", e.sensing.step_distance_m},
                  {"step_angle_deg", e.sensing.step_angle_deg},
                  {"sense_while_moving", e.sensing.sense_while_moving}};
  j["learning"] = {{"enabled", e.learning.enabled}, {"miss_discount", e.learning.miss_discount},
                   {"miss_cone_deg", e.learning.miss_cone_deg}};
  return j;
}

std::string toYaml(const exploration::ExplorationConfig& c) { return toYaml(toJson(c), kSections); }

std::string toYaml(const json& config, const std::vector<std::string>& section_order) {
  json j = config;
  // Keys whose "none" means "derive it" are left out rather than written as null, so the file
  // reads back through the same loaders.
  for (auto& [section, body] : j.items()) {
    if (!body.is_object()) continue;
    for (auto it = body.begin(); it != body.end();) {
      if (it->is_null()) it = body.erase(it);
      else ++it;
    }
  }
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (const auto& key : section_order) {
    if (!j.contains(key)) continue;
    out << YAML::Key << key << YAML::Value;
    emit(out, j[key]);
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace nbv::io
