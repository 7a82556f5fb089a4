#include "nbv/core/error.hpp"
#include "nbv/core/exit_status.hpp"

#include <cstring>
#include <iostream>

namespace nbv {
namespace {
std::string join(const std::string& file, const std::string& field, const std::string& message) {
  std::string out;
  if (!file.empty()) out += file + ": ";
  if (!field.empty()) out += field + ": ";
  return out + message;
}
}  // namespace

InputError::InputError(const std::string& file, const std::string& field, const std::string& message)
    : std::runtime_error(join(file, field, message)) {}

IoError::IoError(const std::string& file, const std::string& what, int errnum)
    : std::runtime_error(join(file, what, errnum ? std::string(std::strerror(errnum)) : std::string("failed"))) {}

int runReportingErrors(const std::function<int()>& body, const std::function<void(const char*)>& log) {
  auto report = [&](const std::exception& e, int status) {
    std::cerr << "error: " << e.what() << "\n";
    if (log) log(e.what());
    return status;
  };
  try {
    return body();
  } catch (const InputError& e) {
    return report(e, kExitBadInput);
  } catch (const std::exception& e) {
    return report(e, kExitRunFailed);
  }
}

}  // namespace nbv
