// Writes RUN_DIR/report.html with the report library alone, so the browser test of the fixture
// does not depend on the whole CLI being buildable.
#include <iostream>

#include "nbv/report/report.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: nbv_write_report RUN_DIR\n";
    return 2;
  }
  try {
    const auto info = nbv::report::writeReport(argv[1]);
    std::cout << info.html_file << ": " << info.html_bytes << " bytes, " << info.iterations << " iterations, mesh "
              << (info.mesh_included ? "yes" : "no") << "\n";
    for (const auto& n : info.notes) std::cout << "note: " << n << "\n";
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
