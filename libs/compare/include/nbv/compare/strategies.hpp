#pragma once
// The strategies `nbv compare` runs side by side (issue 11), each a named overlay of config keys
// over a base run config. The table is defined once here; `nbv compare --list-strategies` prints
// it, the runs use it, docs/COMPARE.md describes it. An overlay only sets keys: whether a key or
// value exists is the config loader's business, so a strategy whose evaluator or scorer is not
// built fails with the loader's own error naming the key and the value.

#include <cstdint>
#include <string>
#include <vector>

namespace nbv::compare {

/// One key of a config file, as a dotted path ("evaluation.type") and a YAML scalar ("oa").
struct Setting {
  std::string key;
  std::string value;
};

/// A named view-planning strategy: a config file and the keys set over it.
struct Strategy {
  std::string name;
  /// Config file relative to the data directory (configs/paper.yaml), empty = the base config.
  std::string config_file;
  std::vector<Setting> settings;
  std::string description;  ///< one line for --list-strategies --verbose and docs
  /// A Python ranking, "package.module:function" (docs/PYTHON.md), run by `python3 -m nbv explore
  /// --ranking`; empty for the built-in strategies, run by `nbv explore`.
  std::string python_ranking;
};

/// The prefix of a Python strategy in --strategies: `py:package.module:function` ranks the
/// candidates of the `default` strategy's config by the function, `py:package.module:function@S`
/// those of strategy S (its evaluator, scorer and so its stop rule). Its name is the item itself.
inline constexpr const char* kPythonStrategyPrefix = "py:";

/// Every strategy, in the order of tables and plots: paper, default, per_pixel, the seven metrics
/// of Delmerico et al. 2018 (oa, uv, rsv, rse, pc, vgaf, ae; the reference code's visibility), oa,
/// uv and rse with the paper's visibility (oa_paper, uv_paper, rse_paper), random, frontier.
const std::vector<Strategy>& strategies();

/// "all" or a comma-separated list of names (kept in the table's order, duplicates once), then the
/// Python strategies (kPythonStrategyPrefix) in the order given. Throws InputError naming `what`
/// (the option) and the unknown name, listing the known ones, or the malformed Python item.
std::vector<Strategy> selectStrategies(const std::string& list, const std::string& what = "--strategies");

/// A YAML document: `base_yaml` (a config file's text; `name` names it in errors) with every
/// setting applied in order, sections and keys created as needed. Throws InputError when the
/// text is not YAML, or a setting's section is there but not a map.
std::string applySettings(const std::string& base_yaml, const std::string& name, const std::vector<Setting>& settings);

/// The keys a comparison protocol sets over every strategy (docs/COMPARE.md, Protocols):
///  - "stop": none, the config's own ending (Eq. 2's threshold and the stall rule);
///  - "budget:N": the reference harness's (max_calls N, discard_visited): N iterations
///    (stop.max_iterations; each visits a view unless the run ends), Eq. 2's threshold and the stall
///    rule off, and candidates within `exclude_visited_m` of a visited view dropped.
/// Throws InputError naming `what` and the value otherwise (N in [1, 10000]).
std::vector<Setting> protocolSettings(const std::string& protocol, double exclude_visited_m,
                                      const std::string& what = "--protocol");

/// Seeds from "N", "A-B" (inclusive) or a comma list of those, in the given order without
/// repeats. Throws InputError naming `what` and the part that is not a seed or an empty range.
std::vector<std::uint64_t> parseSeeds(const std::string& text, const std::string& what = "--seeds");

/// Comma-separated non-empty items ("a,b" -> {a, b}); InputError naming `what` on an empty item.
std::vector<std::string> splitList(const std::string& text, const std::string& what);

}  // namespace nbv::compare
