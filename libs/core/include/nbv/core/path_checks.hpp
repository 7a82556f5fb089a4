#pragma once
// Tests on user-given paths that never throw. std::filesystem's plain overloads throw
// filesystem_error when the OS refuses the query (a name longer than NAME_MAX, a component that is
// not a directory, no permission), which would escape as a crash instead of the caller's
// InputError naming the file and key. Here such a path is simply not there.
#include <filesystem>
#include <system_error>

namespace nbv {

inline bool pathExists(const std::filesystem::path& p) noexcept {
  std::error_code ec;
  return std::filesystem::exists(p, ec);
}
inline bool isRegularFile(const std::filesystem::path& p) noexcept {
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec);
}
inline bool isDirectory(const std::filesystem::path& p) noexcept {
  std::error_code ec;
  return std::filesystem::is_directory(p, ec);
}

}  // namespace nbv
