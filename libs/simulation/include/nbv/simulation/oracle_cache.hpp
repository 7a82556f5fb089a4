#pragma once
// A coverage oracle computed once per set of inputs and kept in a user cache directory, so that a
// second run on the same scene does not pay for it again (issue 14). The file name is a SHA-256
// of every input the oracle depends on (scene triangles, robot, judge padding, camera, map,
// sensor and oracle configs, exploration volume, code version), so a cached file can never be stale: any
// change gives another name. Files are written atomically (temporary file + rename) and carry a
// checksum; a corrupt file is reported, recomputed and replaced.

#include <functional>
#include <optional>
#include <string>

#include "nbv/robot/robot_model.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/simulation/coverage_oracle.hpp"

namespace nbv::simulation {

/// Everything CoverageOracle::compute's result depends on. The caller builds the caster, robot
/// model and judge it passes to compute() from these same values.
struct OracleInputs {
  const scene::Scene* scene = nullptr;        ///< its triangles and the robot's base pose
  const robot::RobotConfig* robot = nullptr;  ///< its fields and the YAML and URDF file contents
  double judge_padding_m = 0;                 ///< the CollisionJudge's padding
  sensor::CameraIntrinsics camera;
  map::MapConfig map;
  Aabb volume;                                ///< exploration volume
  OracleConfig oracle;
  OracleSensing sensing;                      ///< the run's sensor section and the arm's rendering
  /// Identifies the code that computes the oracle (the CLI: a digest of its executable and the
  /// libraries it loaded); a new build gives new keys.
  std::string code_version;
};

/// Hex SHA-256 of the inputs. Throws InputError when a file the robot names cannot be read.
std::string oracleCacheKey(const OracleInputs& inputs);

/// Hex SHA-256 of the simulated world a run explores: the scene's triangles, the robot's base pose
/// and start joints, the exploration volume, and every field and file (YAML, URDF) of the robot's
/// description. A run records it at its start, and `--resume` refuses a run whose world has changed
/// since. Throws InputError when a file the robot names cannot be read.
std::string worldDigest(const scene::Scene& scene, const robot::RobotConfig& robot);

/// Where cached oracles live: $NBV_CACHE_DIR, else $XDG_CACHE_HOME/nbv-explorer, else
/// $HOME/.cache/nbv-explorer; empty when none of these is set.
std::string defaultCacheDir();

/// Hex SHA-256 of a file's bytes. Throws InputError naming the file when it cannot be read.
std::string fileDigest(const std::string& file);

/// How the oracle was obtained.
struct CachedOracle {
  CoverageOracle oracle;
  bool from_cache = false;  ///< true: read from `file`, compute() was not called
  std::string file;         ///< the cache file read or written; empty when the cache is off
};

/// The oracle for `key` from `cache_dir` when a valid file holds it, else compute() stored there
/// (a directory that cannot be written only costs a warning). An empty cache_dir turns the cache
/// off: compute() is called and nothing is written. A corrupt file (bad magic, size, checksum,
/// key or counts) is logged as a warning and replaced by a fresh computation. Processes asking
/// (or threads) asking for the same key at once compute it once: the others wait on a lock file
/// beside it (flock) and then read it.
CachedOracle loadOrComputeOracle(const std::string& key, const std::string& cache_dir,
                                 const std::function<CoverageOracle()>& compute);

}  // namespace nbv::simulation
