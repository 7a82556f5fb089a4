#include <spdlog/spdlog.h>


#include "commands.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/exit_status.hpp"
#include "nbv/robot_meshes/robot_meshes.hpp"

int main(int argc, char** argv) {
  nbv::robot_meshes::install();  // every command accepts an arm whose URDF has collision meshes
  CLI::App app{"nbv: autonomous next-best-view scene exploration (Santos et al. 2020)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "nbv 0.1.0");
  auto* bench = app.add_subcommand("bench", "side-by-side benchmarks against library baselines");
  bench->require_subcommand(1);
  nbv::cli::registerScenes(app);
  nbv::cli::registerGenerateScene(app);
  nbv::cli::registerRender(app);
  nbv::cli::registerBenchMap(*bench);
  nbv::cli::registerEvaluate(app);
  nbv::cli::registerBenchEval(*bench);
  nbv::cli::registerBenchScale(*bench);
  nbv::cli::registerExplore(app);
  nbv::cli::registerReport(app);
  nbv::cli::registerCompare(app);
  nbv::cli::registerIntegrate(app);
  nbv::cli::registerHuman(app);
  nbv::cli::registerCover(app);
  return nbv::runReportingErrors([&]() -> int {
    try {
      app.parse(argc, argv);
    } catch (const CLI::RuntimeError& e) {
      return e.get_exit_code();  // a subcommand's own exit code (see ExitCode)
    } catch (const CLI::ParseError& e) {
      const int rc = app.exit(e);
      return rc == 0 ? 0 : nbv::cli::kBadInput;
    }
    return 0;
  });
}
