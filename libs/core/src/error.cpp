#include "nbv/core/error.hpp"

#include <cstring>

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

}  // namespace nbv
