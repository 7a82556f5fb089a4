#pragma once
// `nbv compare --emit slurm`: the grid as a Slurm job array (docs/COMPARE.md, "On a Slurm
// cluster"). Array task K runs cell K (`nbv compare --cell K --out DIR`), which reads what to run
// from DIR/grid.json and DIR/configs/, so a cell on the cluster runs what the local run's cell K
// runs; the script only says which cells, how many at a time and with which environment.

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace nbv::compare {

/// One job array over cells of a grid.
struct SlurmJob {
  std::string nbv;                 ///< absolute path of the nbv binary the cells run
  std::string out_dir;             ///< the grid's directory, absolute (shared by every node)
  std::vector<std::size_t> cells;  ///< the cells to run, non-empty
  int max_running = 0;             ///< at most this many tasks at once (sbatch's `%N`), 0: no limit
  /// Variables the script exports before the cell runs, in order (the data and cache directories
  /// of the machine that wrote it, so every node reads the same scenes and shares one cache).
  std::vector<std::pair<std::string, std::string>> environment;
};

/// sbatch's --array value for `cells`: sorted, repeats once, consecutive runs as ranges
/// ({0, 1, 2, 5, 7, 8} -> "0-2,5,7-8"). Throws std::logic_error for no cells.
std::string arraySpec(std::vector<std::size_t> cells);

/// The sbatch script: one task per cell, one CPU each, its output in DIR/slurm/cell_<K>.out.
/// Throws InputError naming --out when the directory cannot stand in an #SBATCH line (whitespace
/// or '%', which sbatch reads as a file name pattern).
std::string slurmScript(const SlurmJob& job);

/// Where `nbv compare --emit slurm --out DIR` writes the script: DIR/slurm/compare.sbatch.
std::string slurmScriptFile(const std::string& out_dir);

/// `text` as one shell word in single quotes ('it'\''s').
std::string shellQuote(const std::string& text);

}  // namespace nbv::compare
