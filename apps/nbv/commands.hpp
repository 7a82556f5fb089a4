#pragma once
// Each subcommand lives in cmd_<name>.cpp and registers itself on the root app. The CLI only wires
// library calls together; no algorithm lives here.
#include <CLI/CLI.hpp>

#include "nbv/core/exit_status.hpp"

namespace nbv::cli {

/// Exit codes: 0 success, 1 the run failed (planner error, ...), 2 bad input (file, field, value);
/// every front end's (nbv::ExitStatus).
enum ExitCode : int { kOk = kExitOk, kRunFailed = kExitRunFailed, kBadInput = kExitBadInput };

void registerScenes(CLI::App& app);
void registerGenerateScene(CLI::App& app);
void registerRender(CLI::App& app);
void registerBenchMap(CLI::App& bench);
void registerEvaluate(CLI::App& app);
void registerBenchEval(CLI::App& bench);
void registerBenchScale(CLI::App& bench);
void registerExplore(CLI::App& app);
void registerReport(CLI::App& app);
void registerCompare(CLI::App& app);
void registerIntegrate(CLI::App& app);
void registerHuman(CLI::App& app);
void registerCover(CLI::App& app);

}  // namespace nbv::cli
