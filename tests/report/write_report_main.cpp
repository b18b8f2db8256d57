// Test helper: writes the report of one study folder (used by the browser test).
#include <iostream>

#include "nudge/report/report.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: nudge_report_write STUDY_DIR\n";
    return 2;
  }
  try {
    const auto r = nudge::report::write_report(argv[1]);
    for (const auto& w : r.warnings) std::cerr << "warning: " << w << "\n";
    std::cout << r.html.string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
