#pragma once
// Shared by the harnesses: a private tmpfs directory per fuzzer process (the parsers under test
// read files, and a per-pid path lets several fuzzers run side by side), and the rule that an
// InputError is the expected rejection while anything else escaping is a finding.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <exception>
#include <string>

namespace nbv::fuzz {

/// /dev/shm/nbv-fuzz-<target>-<pid> (or under TMPDIR when /dev/shm is absent), created once.
inline const std::filesystem::path& workDir(const char* target) {
  static const std::filesystem::path dir = [target] {
    std::filesystem::path base = "/dev/shm";
    if (!std::filesystem::is_directory(base)) base = std::filesystem::temp_directory_path();
    std::filesystem::path d = base / ("nbv-fuzz-" + std::string(target) + "-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Writes `size` bytes to `path`, replacing it.
inline void writeFile(const std::filesystem::path& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

/// The expected rejection; printed when NBV_FUZZ_VERBOSE is set (to check that seeds get deep).
inline void rejected(const std::exception& e) {
  if (std::getenv("NBV_FUZZ_VERBOSE")) std::fprintf(stderr, "rejected: %s\n", e.what());
}

/// Data files (robots, scenes) come from the source tree, whatever the working directory.
inline void useSourceData() { ::setenv("NBV_DATA_DIR", NBV_SOURCE_DIR, 0); }

}  // namespace nbv::fuzz
