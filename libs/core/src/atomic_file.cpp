#include "nbv/core/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <filesystem>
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
    if (ec) throw IoError(path, "cannot create its directory", ec.value());
  }
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  // POSIX calls rather than a stream: the failure's errno (ENOSPC, EIO, EACCES) is the message.
  const auto fail = [&](const char* what, int errnum) {
    ::unlink(tmp.c_str());
    throw IoError(path, what, errnum);
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("cannot open for writing", errno);
  for (std::size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = n < 0 ? errno : EIO;
      ::close(fd);
      fail("write failed", e);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) fail("write failed", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot replace the file", errno);
}

}  // namespace nbv
