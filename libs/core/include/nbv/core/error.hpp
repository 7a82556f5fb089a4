#pragma once
// Error policy (DESIGN.md example 5): expected outcomes such as "IK found no solution" are values
// (std::optional, status enums); bad input from a user raises InputError with a message naming the
// file, the field and the value; misuse of the API by a programmer raises std::logic_error.

#include <stdexcept>
#include <string>

namespace nbv {

/// Bad user input: a file, a field or a value that cannot be used. what() names all three.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  /// "<file>: <field>: <message>", leaving out the parts that are empty.
  InputError(const std::string& file, const std::string& field, const std::string& message);
};

/// A file that could not be written or read for a reason of the system, not of its content: a full
/// disk (ENOSPC), an I/O error (EIO), a permission refused. what() names the file and the cause.
/// Not an InputError: the input was fine, and a run stopped by it can be resumed once the cause is
/// gone (`nbv explore` records status io_error and exits 1).
class IoError : public std::runtime_error {
 public:
  /// "<file>: <what>: <strerror(errnum)>" (the cause left out when errnum is 0).
  IoError(const std::string& file, const std::string& what, int errnum);
};

/// Work stopped before it completed because a stop was asked for (a signal during set-up).
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(const std::string& message) : std::runtime_error(message) {}
};

/// A run that failed for a reason other than bad input (a planner error, a sensor that stopped).
class RunError : public std::runtime_error {
 public:
  explicit RunError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace nbv
