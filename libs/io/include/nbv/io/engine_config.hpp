#pragma once
// The engine's part of a run config file (configs/default.yaml lists every parameter with its
// default): the top level declared by exploration::declare(V&, ExplorationConfig&) -- seed, map,
// camera, sampling, evaluation, scoring, planning, stop, sensing, learning. A front end adds its
// own sections (the simulator: noise, oracle, see nbv/simulation/run_config.hpp); unknown keys
// anywhere are errors naming the key. Links only the engine (exploration and below), never a
// simulator; yaml-cpp stays inside the .cpp.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nbv/core/config.hpp"
#include "nbv/exploration/config.hpp"

namespace nbv::io {

/// Dump visitor: every declared field into a JSON object (optional none = null, Vec3 = [x, y, z]).
class JsonWriter {
 public:
  explicit JsonWriter(nlohmann::json& out) : out_(out) {}
  template <typename T>
  void operator()(const char* key, const T& value, const char*, const config::Check& = {}) {
    out_[key] = value;
  }
  void operator()(const char* key, const Vec3& v, const char*, const config::Check& = {}) {
    out_[key] = nlohmann::json::array({v.x(), v.y(), v.z()});
  }
  template <typename T>
  void operator()(const char* key, const std::optional<T>& v, const char* doc, const config::Check& check = {}) {
    if (v) (*this)(key, *v, doc, check);
    else out_[key] = nullptr;
  }
  void rule(const char*, bool, const std::string&) {}
  template <typename S, typename... Loader>
  void section(const char* key, S& sub, Loader&&...) {
    JsonWriter w(out_[key]);
    declare(w, sub);
  }

 private:
  nlohmann::json& out_;
};

/// Any declared config as JSON (summary.json "config" for a whole run config).
template <typename S>
nlohmann::json configToJson(S config) {
  nlohmann::json j = nlohmann::json::object();
  JsonWriter w(j);
  declare(w, config);
  return j;
}

/// A run config's JSON as YAML, top-level keys in `section_order` (others are left out), keys
/// within a section sorted. Keys whose null means "derive it" are left out, so the file reads
/// back through the same loaders.
std::string toYaml(const nlohmann::json& config, const std::vector<std::string>& section_order);
/// Any declared top-level config as YAML, sections in declaration order.
template <typename S>
std::string configToYaml(const S& config) {
  return toYaml(configToJson(config), config::keysOf(config));
}

/// Doc visitor: one row per declared key (section, key, default, check, doc string).
class DocWriter {
 public:
  struct Row {
    std::string section, key, default_value, check, doc;
  };
  template <typename T>
  void operator()(const char* key, const T& value, const char* doc, const config::Check& check = {}) {
    nlohmann::json one;
    JsonWriter w(one);
    w(key, value, doc, check);
    const std::string d = one[key].is_null() ? "none" : one[key].dump();
    rows_.push_back({section_, key, d, check.describe(), doc});
  }
  void rule(const char*, bool, const std::string&) {}
  template <typename S, typename... Loader>
  void section(const char* key, S& sub, Loader&&...) {
    const std::string outer = section_;
    section_ = key;
    declare(*this, sub);
    section_ = outer;
  }
  const std::vector<Row>& rows() const { return rows_; }

 private:
  std::string section_;
  std::vector<Row> rows_;
};

/// Markdown reference of every key: one table per section, from the declarations' doc strings.
std::string keyReference(const std::vector<DocWriter::Row>& rows);
template <typename S>
std::string configKeyReference(S config) {
  DocWriter w;
  declare(w, config);
  return keyReference(w.rows());
}

/// The engine's top-level keys of a run config, in file order.
std::vector<std::string> engineSections();

/// Reads the engine's sections from a run config's top level. `front_end_sections` are the keys
/// the caller reads itself: they are allowed here, any other key is an InputError naming it.
exploration::ExplorationConfig readExplorationConfig(const YamlReader& top,
                                                     const std::vector<std::string>& front_end_sections = {});
/// Parses a file holding only engine sections (e.g. a ROS node's config).
exploration::ExplorationConfig loadExplorationConfig(const std::string& file);

/// Every engine parameter as JSON, one object per section, and as YAML.
nlohmann::json toJson(const exploration::ExplorationConfig& config);
std::string toYaml(const exploration::ExplorationConfig& config);

}  // namespace nbv::io
