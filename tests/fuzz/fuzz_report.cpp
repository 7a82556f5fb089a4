// report::writeReport on a run directory whose files are fuzzed. The input is split at lines
// "=====": part 0 is summary.json, 1 iterations.csv, 2 poses.csv, 3... iterations/iter_000.json...
// The mesh is left out (it would reload a scene per input); the HTML goes to the tmpfs dir.
#include <string>
#include <system_error>

#include "fuzz_util.hpp"
#include "nbv/core/error.hpp"
#include "nbv/report/report.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  nbv::fuzz::useSourceData();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  const fs::path dir = nbv::fuzz::workDir("report") / "run";
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir / "iterations");
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string sep = "\n=====\n";
  std::size_t begin = 0;
  for (int part = 0; begin <= text.size() && part < 64; ++part) {
    std::size_t end = text.find(sep, begin);
    if (end == std::string::npos) end = text.size();
    fs::path file;
    if (part == 0) file = dir / "summary.json";
    else if (part == 1) file = dir / "iterations.csv";
    else if (part == 2) file = dir / "poses.csv";
    else {
      char name[32];
      std::snprintf(name, sizeof(name), "iter_%03d.json", part - 3);
      file = dir / "iterations" / name;
    }
    nbv::fuzz::writeFile(file, data + begin, end - begin);
    begin = end + sep.size();
  }
  nbv::report::ReportOptions options;
  options.include_mesh = false;
  options.max_map_bytes = 1u << 20;
  try {
    (void)nbv::report::writeReport(dir.string(), (dir / "report.html").string(), options);
  } catch (const nbv::InputError& e) {
    nbv::fuzz::rejected(e);
  }
  return 0;
}
