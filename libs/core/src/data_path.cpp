#include "nbv/core/data_path.hpp"
#include "nbv/core/path_checks.hpp"

#include <cstdlib>
#include <filesystem>

#ifndef NBV_SOURCE_DATA_DIR
#define NBV_SOURCE_DATA_DIR ""
#endif
#ifndef NBV_INSTALL_DATA_DIR
#define NBV_INSTALL_DATA_DIR ""
#endif

namespace nbv {

std::string dataDir() {
  if (const char* env = std::getenv("NBV_DATA_DIR"); env && *env) return env;
  namespace fs = std::filesystem;
  const std::string source = NBV_SOURCE_DATA_DIR;
  if (!source.empty() && pathExists(fs::path(source) / "scenes")) return source;
  return NBV_INSTALL_DATA_DIR;
}

std::string dataPath(const std::string& relative) {
  return (std::filesystem::path(dataDir()) / relative).string();
}

}  // namespace nbv
