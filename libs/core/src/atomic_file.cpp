#include "nbv/core/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "nbv/core/error.hpp"

namespace nbv {

namespace fs = std::filesystem;

void writeFileAtomically(const std::string& path, std::string_view bytes) {
  static std::atomic<unsigned long> counter{0};
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec) throw InputError(path, "", "cannot create its directory: " + ec.message());
  }
  const fs::path tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  const auto fail = [&](const std::string& why) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw InputError(path, "", why);
  };
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail("cannot open for writing");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) fail("write failed");
  }
  fs::rename(tmp, target, ec);
  if (ec) fail("cannot replace the file: " + ec.message());
}

}  // namespace nbv
