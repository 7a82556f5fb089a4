#include "cli_parameters.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>

#include "nbv/core/error.hpp"

namespace nbv::ros2 {

std::vector<std::string> optionArguments(CLI::App& app, const std::vector<Parameter>& params,
                                         const std::vector<std::string>& args, std::vector<Parameter>& engine) {
  std::vector<std::string> out;
  for (const Parameter& p : params) {
    std::string flag = "--" + p.name;
    std::replace(flag.begin(), flag.end(), '_', '-');
    CLI::Option* opt = p.name.find('.') == std::string::npos ? app.get_option_no_throw(flag) : nullptr;
    if (!opt) {
      engine.push_back(p);
      continue;
    }
    const bool given = std::any_of(args.begin(), args.end(), [&](const std::string& a) {
      return a == flag || a.rfind(flag + "=", 0) == 0;
    });
    if (given) continue;
    const YAML::Node v = YAML::Load(p.value);
    if (v.IsSequence()) {
      if (opt->get_items_expected_max() < 2) throw InputError(p.source, p.name, "takes one value, not a list");
      out.push_back(flag);
      for (const auto& item : v) out.push_back(item.as<std::string>());
    } else if (v.IsScalar()) {
      out.push_back(flag + "=" + v.as<std::string>());
    } else {
      throw InputError(p.source, p.name, "takes a value, not a map");
    }
  }
  return out;
}

}  // namespace nbv::ros2
