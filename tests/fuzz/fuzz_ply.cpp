// readPlyPoints on arbitrary bytes: every outcome is a point list or an InputError.
#include "fuzz_util.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/point_cloud.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = nbv::fuzz::workDir("ply") / "input.ply";
  nbv::fuzz::writeFile(file, data, size);
  try {
    (void)nbv::readPlyPoints(file.string());
  } catch (const nbv::InputError& e) {
    nbv::fuzz::rejected(e);
  }
  return 0;
}
