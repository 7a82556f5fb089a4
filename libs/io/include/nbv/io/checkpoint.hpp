#pragma once
// A run's state after a completed iteration, on disk (docs/RUN_OUTPUT.md "checkpoint/"):
// <dir>/checkpoint/state.json (format nbv-checkpoint/2: the loop's LoopState but its
// kCheckpointBinary fields, the front end's own state, the writer's totals) names a chain of
// binary files, a full snapshot then deltas (nbv-ckpt/1: the map's tiles, the learnt misses and
// the no-return space's new indices changed since the file before; a section per field, a miss
// map's as voxel, count, directions, an index set's as count, ascending u32 indices). Every file is written atomically and state.json last, so whenever
// a run dies the checkpoint on disk is a complete one; the files no state.json names go after.
// nbv-checkpoint/1 (state.json with every field, and a whole .ot map) is still read.

#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nbv/core/config.hpp"
#include "nbv/exploration/explorer.hpp"

namespace nbv::io {

/// The `checkpoint:` section of a run config.
struct CheckpointConfig {
  /// Checkpoints per full snapshot: the ones between write what changed since the one before.
  /// A resume replays the chain, so this bounds its length; 1 writes every one whole.
  int full_every = 10;
};

template <class V>
void declare(V& v, CheckpointConfig& c) {
  v("full_every", c.full_every,
    "checkpoints per full snapshot; those between write only the map tiles and misses changed since the last (1: all full)",
    config::Check::range(1, 1000000));
}
constexpr config::ErrorStyle errorStyle(const CheckpointConfig*) { return config::ErrorStyle::KeyPath; }

/// What `nbv explore --resume` reads back.
struct Checkpoint {
  exploration::LoopState loop;  ///< the misses too (read from the chain)
  nlohmann::json front_end;     ///< the front end's state (simulator: arm joints, frames captured)
  nlohmann::json writer;        ///< RunWriter totals (RunWriter::state)
  std::string map_file;         ///< nbv-checkpoint/1: the .ot to load with map::loadOccupancyMap
  std::vector<std::string> chain;  ///< nbv-checkpoint/2: the binary files, full snapshot first (paths)
};

/// LoopState as JSON and back, every field (exact: doubles round-trip through their shortest
/// decimal form).
nlohmann::json toJson(const exploration::LoopState& state);
/// InputError naming `file` and the key when a field is missing or malformed.
exploration::LoopState loopStateFromJson(const nlohmann::json& j, const std::string& file);

/// Writes the checkpoints of one run: the first one, every full_every-th after it, and any whose
/// map does not track its changes (OccupancyMap::tracksChanges) or is another map are full
/// snapshots; the others write the map tiles changed and the misses grown since the previous
/// save. IoError when a file cannot be written: the checkpoint before stays the one on disk, and
/// the next save is a full one.
class CheckpointWriter {
 public:
  explicit CheckpointWriter(std::string run_dir, CheckpointConfig config = {});
  void save(const exploration::LoopState& loop, const map::OccupancyMap& map, const nlohmann::json& front_end,
            const nlohmann::json& writer);
  /// Size of the binary file the last save wrote, and whether it was a full snapshot.
  std::size_t lastBytes() const { return last_bytes_; }
  bool lastWasFull() const { return last_full_; }

 private:
  std::string run_dir_;
  CheckpointConfig config_;
  std::vector<std::string> chain_;  // file names, full snapshot first
  std::uint64_t sequence_ = 0;      // the last file's
  const map::OccupancyMap* map_ = nullptr;
  std::uint64_t map_changes_ = 0;   // map_->changeCount() at the last save
  // Directions written per voxel, per kCheckpointBinary field: a voxel whose count differs is
  // written again. Misses only grow (VisibilityWeights), so this is the whole change set.
  std::map<std::string, std::vector<std::uint8_t>> written_;
  // Indices written per index-set field (the no-return space) since the last full snapshot.
  std::map<std::string, std::vector<std::uint32_t>> written_sets_;
  std::size_t last_bytes_ = 0;
  bool last_full_ = false;
};

/// Writes a checkpoint of `run_dir` (creates checkpoint/) as a full snapshot.
void saveCheckpoint(const std::string& run_dir, const exploration::LoopState& loop, const map::OccupancyMap& map,
                    const nlohmann::json& front_end, const nlohmann::json& writer);
/// Reads the checkpoint of `run_dir` and, for nbv-checkpoint/2, the misses of its chain (every file
/// verified); InputError naming the file and the field or byte when there is none or it is bad.
Checkpoint loadCheckpoint(const std::string& run_dir);
/// The map of `checkpoint`: its .ot, or its chain replayed into a map of `config`. InputError
/// naming the file when it does not fit the config (resolution, grid) or is damaged.
std::unique_ptr<map::OccupancyMap> loadCheckpointMap(const Checkpoint& checkpoint, const map::MapConfig& config,
                                                     const Aabb& exploration_volume);

}  // namespace nbv::io
