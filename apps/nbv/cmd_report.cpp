// `nbv report DIR [--out FILE]`: rebuilds the interactive report of a run from its files.
#include <spdlog/spdlog.h>

#include <iostream>

#include "commands.hpp"
#include "nbv/report/report.hpp"

namespace nbv::cli {

void registerReport(CLI::App& app) {
  auto* cmd = app.add_subcommand("report", "build DIR/report.html from a run directory written by `nbv explore`");
  auto run_dir = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("dir", *run_dir, "run directory (summary.json, iterations/)")->required();
  cmd->add_option("--out", *out, "output HTML file (default DIR/report.html)");
  cmd->callback([run_dir, out] {
    const report::ReportInfo info = report::writeReport(*run_dir, *out);
    for (const auto& n : info.notes) spdlog::warn("report: {}", n);
    std::cout << "report: " << info.html_file << " (" << info.html_bytes / 1024 << " KiB, " << info.iterations
              << " iterations" << (info.mesh_included ? ", ground-truth mesh" : ", no mesh") << ")\n";
  });
}

}  // namespace nbv::cli
