#include "nbv/simulation/snapshot_arm.hpp"

#include <stdexcept>

namespace nbv::simulation {

exploration::ExecutionResult SnapshotArm::followPath(const std::vector<VectorX>&, const std::function<void(std::size_t)>&) {
  throw std::logic_error("SnapshotArm does not move");
}

}  // namespace nbv::simulation
