#pragma once
// How a front end's process ends on an error (error.hpp's policy at the process boundary): the
// CLI, the ROS 1 and ROS 2 nodes and simulators share one mapping and one wording.

#include <functional>

namespace nbv {

/// The exit status of every front end's process: a run that failed is 1, bad input 2.
enum ExitStatus : int { kExitOk = 0, kExitRunFailed = 1, kExitBadInput = 2 };

/// Runs a front end's `body` and turns what escapes it into the exit status: an InputError is
/// kExitBadInput, any other std::exception kExitRunFailed, each printed as "error: <what>" on
/// stderr (the CLI's wording, which the front ends' tests compare) and passed to `log` (may be
/// empty: a ROS node's fatal log line). Otherwise body's own status.
int runReportingErrors(const std::function<int()>& body, const std::function<void(const char*)>& log = {});

}  // namespace nbv
