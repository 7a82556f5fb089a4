#pragma once
#include <string>

namespace nbv {

/// Root of the built-in data (scenes/, robots/, configs/): $NBV_DATA_DIR when set, else the source
/// tree the binary was built from, else the install prefix's share/nbv.
std::string dataDir();

/// `relative` resolved against dataDir().
std::string dataPath(const std::string& relative);

}  // namespace nbv
