#include "nbv/compare/strategies.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <limits>
#include <set>

#include "nbv/core/error.hpp"

namespace nbv::compare {

namespace {

/// Every per-pixel strategy (per_pixel and the metrics) casts one ray every 4 pixels per axis, as
/// the reference harness casts a subsampled grid (its ray_resolution_x/y). At 40 mm the grid's
/// spacing, 4 x 5.5 mm at the 3.5 m far plane, stays below a voxel's side, so no voxel face seen
/// square-on falls between rays; at stride 1 per_pixel alone took a third of the grid's CPU
/// (docs/COMPARE.md). per_pixel at stride 1, the full-resolution reference Algorithm 1 is measured
/// against, stays `nbv explore`'s and `nbv bench eval`'s.
constexpr const char* kPixelStride = "4";

/// A per-pixel information-gain metric of Delmerico et al. 2018 ranked by its value alone.
Strategy metric(const char* name, const char* description) {
  return {name,
          "",
          {{"evaluation.type", name}, {"scoring.type", "metric"}, {"evaluation.pixel_stride", kPixelStride}},
          description};
}

}  // namespace

const std::vector<Strategy>& strategies() {
  static const std::vector<Strategy> table = {
      {"paper", "configs/paper.yaml", {}, "Algorithm 1 with Eq. 2, the paper's algorithm (configs/paper.yaml itself)"},
      {"default", "", {}, "the base config (--config, configs/default.yaml): our best configuration"},
      {"per_pixel", "", {{"evaluation.type", "per_pixel"}, {"evaluation.pixel_stride", kPixelStride}},
       "per-pixel ray casting counting unknown voxels, scored by Eq. 2"},
      metric("oa", "occlusion aware: voxel entropy weighted by the reference code's visibility prod P_o (Delmerico et al. 2018)"),
      metric("uv", "unobserved voxel: unknown voxels the rays reach, reference visibility (Delmerico et al. 2018)"),
      metric("rsv", "rear side voxel: unknown voxels right behind an occupied one (Delmerico et al. 2018)"),
      metric("rse", "rear side entropy: the rear side voxels' entropy, reference visibility (Delmerico et al. 2018)"),
      metric("pc", "proximity count: unknown voxels weighted by their closeness to occupied ones (Delmerico et al. 2018)"),
      metric("vgaf", "Vasquez-Gomez area factor: balance of occupied and unknown area seen (Delmerico et al. 2018)"),
      metric("ae", "average entropy: mean entropy of the voxels the rays traverse (Delmerico et al. 2018)"),
      metric("oa_paper", "occlusion aware with the paper's visibility prod (1 - P_o)"),
      metric("uv_paper", "unobserved voxel with the paper's visibility prod (1 - P_o)"),
      metric("rse_paper", "rear side entropy with the paper's visibility prod (1 - P_o)"),
      {"random", "", {{"scoring.type", "random"}}, "a uniformly random valid candidate (the floor)"},
      metric("frontier", "the candidate that sees the most frontier voxels (free next to unknown)"),
  };
  return table;
}

std::vector<std::string> splitList(const std::string& text, const std::string& what) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (true) {
    const std::size_t comma = text.find(',', at);
    std::string item = text.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (item.empty()) throw InputError(what, "", "'" + text + "': an empty item (expected a comma-separated list)");
    out.push_back(item);
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return out;
}

namespace {

std::string knownNames() {
  std::string names;
  for (const Strategy& s : strategies()) names += (names.empty() ? "" : ", ") + s.name;
  return names;
}

const Strategy& builtIn(const std::string& name, const std::string& what) {
  for (const Strategy& s : strategies())
    if (s.name == name) return s;
  throw InputError(what, "", "unknown strategy '" + name + "' (known: " + knownNames() + ", or all)");
}

/// `py:package.module:function[@base]`: the base strategy's config, ranked by the function.
Strategy pythonStrategy(const std::string& item, const std::string& what) {
  const std::string spec = item.substr(std::char_traits<char>::length(kPythonStrategyPrefix));
  const std::size_t at = spec.find('@');
  const std::string ranking = spec.substr(0, at);
  const std::size_t colon = ranking.find(':');
  if (colon == 0 || colon == std::string::npos || colon + 1 == ranking.size())
    throw InputError(what, "", "'" + item + "': expected py:package.module:function or py:package.module:function@STRATEGY");
  const Strategy& base = builtIn(at == std::string::npos ? "default" : spec.substr(at + 1), what);
  return {item, base.config_file, base.settings,
          "Python ranking " + ranking + " over the " + base.name + " strategy's config", ranking};
}

}  // namespace

std::vector<Strategy> selectStrategies(const std::string& list, const std::string& what) {
  const auto& all = strategies();
  if (list == "all") return all;
  std::set<std::string> wanted;
  std::vector<Strategy> python;
  for (const std::string& name : splitList(list, what)) {
    if (name.rfind(kPythonStrategyPrefix, 0) == 0) {
      if (wanted.insert(name).second) python.push_back(pythonStrategy(name, what));
      continue;
    }
    wanted.insert(builtIn(name, what).name);
  }
  std::vector<Strategy> out;
  for (const Strategy& s : all)
    if (wanted.count(s.name)) out.push_back(s);
  out.insert(out.end(), python.begin(), python.end());
  return out;
}

std::vector<Setting> protocolSettings(const std::string& protocol, double exclude_visited_m, const std::string& what) {
  if (protocol == "stop") return {};
  const std::string prefix = "budget:";
  const std::string n = protocol.rfind(prefix, 0) == 0 ? protocol.substr(prefix.size()) : "";
  const bool digits = !n.empty() && n.size() <= 5 && std::all_of(n.begin(), n.end(), [](unsigned char c) { return std::isdigit(c); });
  if (!digits || std::stoi(n) < 1 || std::stoi(n) > 10000)
    throw InputError(what, "", "'" + protocol + "': expected stop or budget:N (N views, 1 to 10000)");
  if (!(exclude_visited_m >= 0))
    throw InputError("--exclude-visited-m", "", "must be >= 0 m, got " + std::to_string(exclude_visited_m));
  char d[32];
  std::snprintf(d, sizeof d, "%.17g", exclude_visited_m);
  return {{"stop.max_iterations", std::to_string(std::stoi(n))},
          {"stop.score_threshold", "0"},
          {"stop.stall_iterations", "0"},
          {"sampling.exclude_visited_m", d}};
}

std::string applySettings(const std::string& base_yaml, const std::string& name, const std::vector<Setting>& settings) {
  YAML::Node root;
  try {
    root = YAML::Load(base_yaml);
  } catch (const YAML::Exception& e) {
    throw InputError(name, "", std::string("not valid YAML: ") + e.what());
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw InputError(name, "", "expected a map of config sections at the top level");
  for (const Setting& s : settings) {
    // Walk the dotted path, creating sections; yaml-cpp nodes are handles, so `node = node[k]`
    // would assign through them: keep a list of handles instead.
    std::vector<YAML::Node> path{root};
    std::size_t at = 0;
    std::string walked;
    while (true) {
      const std::size_t dot = s.key.find('.', at);
      const std::string part = s.key.substr(at, dot == std::string::npos ? std::string::npos : dot - at);
      if (part.empty()) throw std::logic_error("applySettings: empty part in key '" + s.key + "'");
      if (dot == std::string::npos) {
        path.back()[part] = s.value;
        break;
      }
      walked += (walked.empty() ? "" : ".") + part;
      YAML::Node next = path.back()[part];
      if (!next.IsDefined() || next.IsNull()) {
        path.back()[part] = YAML::Node(YAML::NodeType::Map);
        next = path.back()[part];
      }
      if (!next.IsMap()) throw InputError(name, walked, "expected a map to set " + s.key + " in");
      path.push_back(next);
      at = dot + 1;
    }
  }
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

namespace {

std::uint64_t parseSeed(const std::string& text, const std::string& whole, const std::string& what) {
  const bool digits = !text.empty() && std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); });
  if (!digits || text.size() > 19)
    throw InputError(what, "", "'" + whole + "': '" + text + "' is not a seed (a non-negative integer; ranges as 1-6)");
  return std::stoull(text);
}

}  // namespace

std::vector<std::uint64_t> parseSeeds(const std::string& text, const std::string& what) {
  std::vector<std::uint64_t> out;
  std::set<std::uint64_t> seen;
  const auto add = [&](std::uint64_t s) {
    if (seen.insert(s).second) out.push_back(s);
  };
  for (const std::string& part : splitList(text, what)) {
    const std::size_t dash = part.find('-');
    if (dash == std::string::npos) {
      add(parseSeed(part, text, what));
      continue;
    }
    const std::uint64_t a = parseSeed(part.substr(0, dash), text, what), b = parseSeed(part.substr(dash + 1), text, what);
    if (b < a) throw InputError(what, "", "'" + part + "' is an empty range (the first seed is larger than the last)");
    if (b - a >= 100000) throw InputError(what, "", "'" + part + "' spans more than 100000 seeds");
    for (std::uint64_t s = a;; ++s) {
      add(s);
      if (s == b) break;
    }
  }
  return out;
}

}  // namespace nbv::compare
