#pragma once
// A run's state after a completed iteration, on disk: <dir>/checkpoint/state.json (the loop's
// LoopState, the front end's own state, the writer's totals) and the map it names,
// <dir>/checkpoint/map_<iteration>.ot (full log-odds). The map is written first and state.json
// replaced atomically after it, so whenever a run dies the checkpoint on disk is a complete one.

#include <nlohmann/json.hpp>
#include <string>

#include "nbv/exploration/explorer.hpp"

namespace nbv::io {

/// What `nbv explore --resume` reads back.
struct Checkpoint {
  exploration::LoopState loop;
  nlohmann::json front_end;  ///< the front end's state (simulator: arm joints, frames captured)
  nlohmann::json writer;     ///< RunWriter totals (RunWriter::state)
  std::string map_file;      ///< the .ot to load with map::loadOccupancyMap
};

/// LoopState as JSON and back (exact: doubles round-trip through their shortest decimal form).
nlohmann::json toJson(const exploration::LoopState& state);
/// InputError naming `file` and the key when a field is missing or malformed.
exploration::LoopState loopStateFromJson(const nlohmann::json& j, const std::string& file);

/// Writes the checkpoint of `run_dir` (creates checkpoint/): map.ot from `map`, then state.json.
void saveCheckpoint(const std::string& run_dir, const exploration::LoopState& loop, const map::OccupancyMap& map,
                    const nlohmann::json& front_end, const nlohmann::json& writer);
/// Reads the checkpoint of `run_dir`; InputError naming the file when there is none or it is bad.
Checkpoint loadCheckpoint(const std::string& run_dir);

}  // namespace nbv::io
