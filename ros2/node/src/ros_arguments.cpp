#include "nbv/ros2/ros_arguments.hpp"

#include <yaml-cpp/yaml.h>

#include <stdexcept>

#include "nbv/core/error.hpp"

namespace nbv::ros2 {

namespace {

std::pair<std::string, std::string> rule(const std::string& flag, const std::string& text) {
  const std::size_t at = text.find(":=");
  if (at == std::string::npos || at == 0)
    throw InputError("--ros-args " + flag + " " + text, "", "expected NAME:=VALUE");
  return {text.substr(0, at), text.substr(at + 2)};
}

void flatten(const YAML::Node& node, const std::string& prefix, const std::string& source,
             std::vector<Parameter>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node) flatten(kv.second, prefix.empty() ? kv.first.as<std::string>() : prefix + "." + kv.first.as<std::string>(), source, out);
    return;
  }
  YAML::Emitter e;
  e << YAML::Flow << node;
  out.push_back({prefix, e.c_str(), source});
}

// rcl's node name matching of a parameter file's top-level key.
bool matches(const std::string& key, const NodeNames& n) {
  const std::string fqn = n.fullyQualified();
  return key == "/**" || key == n.name || key == fqn || key == "/" + n.name || key == "/**/" + n.name;
}

}  // namespace

RosArguments takeRosArguments(std::vector<std::string>& args) {
  RosArguments ros;
  std::vector<std::string> rest;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] != "--ros-args") {
      rest.push_back(args[i]);
      continue;
    }
    for (++i; i < args.size() && args[i] != "--"; ++i) {
      const std::string& flag = args[i];
      if (flag == "--ros-args") continue;
      const bool takes_value = flag == "-r" || flag == "--remap" || flag == "-p" || flag == "--param" ||
                               flag == "--params-file";
      if (!takes_value)
        throw InputError("--ros-args " + flag, "",
                         "not understood (this node takes -r/--remap, -p/--param and --params-file)");
      if (i + 1 >= args.size()) throw InputError("--ros-args " + flag, "", "needs a value");
      const std::string value = args[++i];
      if (flag == "--params-file") {
        ros.params_files.push_back(value);
      } else if (flag == "-p" || flag == "--param") {
        ros.params.push_back(rule(flag, value));
      } else {
        auto [from, to] = rule(flag, value);
        if (from == "__node" || from == "__name") ros.names.name = to;
        else if (from == "__ns") ros.names.ns = to;
        else ros.names.remaps.emplace_back(from, to);
      }
    }
  }
  try {
    ros.names.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError("--ros-args -r", "", e.what());
  }
  args = std::move(rest);
  return ros;
}

std::vector<Parameter> nodeParameters(const RosArguments& ros) {
  std::vector<Parameter> out;
  for (const std::string& file : ros.params_files) {
    YAML::Node top;
    try {
      top = YAML::LoadFile(file);
    } catch (const YAML::Exception& e) {
      throw InputError(file, "", std::string("not a readable YAML file: ") + e.what());
    }
    if (!top.IsMap()) throw InputError(file, "", "a parameter file is a map of node names, each with ros__parameters");
    for (const auto& node : top) {
      const std::string key = node.first.as<std::string>();
      if (!node.second.IsMap()) throw InputError(file, key, "must be a map holding ros__parameters");
      for (const auto& kv : node.second)
        if (kv.first.as<std::string>() != "ros__parameters")
          throw InputError(file, key + "." + kv.first.as<std::string>(), "unknown key (a node entry holds ros__parameters only)");
      if (!matches(key, ros.names)) continue;
      const YAML::Node params = node.second["ros__parameters"];
      if (!params.IsMap()) throw InputError(file, key + ".ros__parameters", "must be a map of parameters");
      flatten(params, "", file, out);
    }
  }
  for (const auto& [name, value] : ros.params) {
    try {
      YAML::Load(value);
    } catch (const YAML::Exception& e) {
      throw InputError("-p " + name + ":=" + value, "", std::string("not a YAML value: ") + e.what());
    }
    out.push_back({name, value, "-p " + name + ":=" + value});
  }
  return out;
}

std::string parametersAsYaml(const std::vector<Parameter>& params, const std::string& base_yaml) {
  YAML::Node root = base_yaml.empty() ? YAML::Node(YAML::NodeType::Map) : YAML::Load(base_yaml);
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  for (const Parameter& p : params) {
    // Descend by the dotted name, making maps where there are none. yaml-cpp's operator[] returns
    // handles, so each level is re-fetched from its parent rather than reassigned.
    std::vector<std::string> parts;
    for (std::size_t at = 0;;) {
      const std::size_t dot = p.name.find('.', at);
      parts.push_back(p.name.substr(at, dot == std::string::npos ? std::string::npos : dot - at));
      if (dot == std::string::npos) break;
      at = dot + 1;
    }
    std::vector<YAML::Node> chain{root};
    for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
      YAML::Node next = chain.back()[parts[k]];
      if (!next.IsMap()) {
        chain.back()[parts[k]] = YAML::Node(YAML::NodeType::Map);
        next = chain.back()[parts[k]];
      }
      chain.push_back(next);
    }
    chain.back()[parts.back()] = YAML::Load(p.value);
  }
  YAML::Emitter e;
  e << root;
  return e.c_str();
}

}  // namespace nbv::ros2
