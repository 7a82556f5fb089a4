// A front end that writes runs without the simulator (a ROS node, say): reads the engine config
// and writes a run directory. Built against nbv::io + nbv::exploration only; check_engine_links.sh
// fails when its link line or its loaded libraries name the simulator's dependencies.
#include <iostream>

#include "nbv/io/engine_config.hpp"
#include "nbv/io/run_writer.hpp"

int main(int argc, char** argv) {
  using namespace nbv;
  exploration::ExplorationConfig cfg;
  if (argc > 1) cfg = io::loadExplorationConfig(argv[1]);
  std::cout << io::toYaml(cfg);
  if (argc > 2) {
    io::RunWriter writer(argv[2], io::RunMetadata{}, io::RunJudges{});
    writer.writeFailure("probe");
  }
  return 0;
}
