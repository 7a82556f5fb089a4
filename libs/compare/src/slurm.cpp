#include "nbv/compare/slurm.hpp"

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "nbv/core/error.hpp"

namespace nbv::compare {

namespace fs = std::filesystem;

std::string arraySpec(std::vector<std::size_t> cells) {
  if (cells.empty()) throw std::logic_error("arraySpec: no cells");
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  std::ostringstream o;
  for (std::size_t i = 0; i < cells.size();) {
    std::size_t j = i;
    while (j + 1 < cells.size() && cells[j + 1] == cells[j] + 1) ++j;
    if (i > 0) o << ",";
    o << cells[i];
    if (j > i) o << "-" << cells[j];
    i = j + 1;
  }
  return o.str();
}

std::string slurmScriptFile(const std::string& out_dir) { return (fs::path(out_dir) / "slurm" / "compare.sbatch").string(); }

std::string shellQuote(const std::string& text) {
  std::string q = "'";
  for (const char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string slurmScript(const SlurmJob& job) {
  // sbatch splits an #SBATCH line at whitespace and expands '%' in file names: such a directory
  // cannot be written there, and quoting is not part of its directive syntax.
  if (job.out_dir.find_first_of(" \t\n%") != std::string::npos)
    throw InputError("--out", "", "'" + job.out_dir + "' holds whitespace or '%', which an #SBATCH line cannot carry");
  const std::string logs = (fs::path(job.out_dir) / "slurm").string();
  std::ostringstream o;
  o << "#!/bin/bash\n"
    << "# nbv compare's grid " << job.out_dir << " as a Slurm job array, written by nbv compare --emit slurm:\n"
    << "# array task K runs cell K of grid.json (nbv compare --collect lists the cells by number).\n"
    << "#   sbatch " << slurmScriptFile(job.out_dir) << "     then, when the tasks are done,\n"
    << "#   nbv compare --collect " << job.out_dir << "\n"
    << "# Options given to sbatch override these lines (--partition, --time, --array=K to redo cell K).\n"
    << "#SBATCH --job-name=nbv-compare\n"
    << "#SBATCH --array=" << arraySpec(job.cells);
  if (job.max_running > 0) o << "%" << job.max_running;
  o << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=1\n"  // the runs' map, sampling and evaluation threads are set to 1
    << "#SBATCH --output=" << logs << "/cell_%a.out\n"
    << "set -eu\n";
  for (const auto& [name, value] : job.environment) o << "export " << name << "=" << shellQuote(value) << "\n";
  o << "exec " << shellQuote(job.nbv) << " compare --cell \"${SLURM_ARRAY_TASK_ID:?not a Slurm array task (submit with sbatch)}\" --out "
    << shellQuote(job.out_dir) << "\n";
  return o.str();
}

}  // namespace nbv::compare
