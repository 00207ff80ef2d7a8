#include "compare.h"

#include <cstdio>
#include <stdexcept>

#include "reports/compare.h"

namespace nf::app {

int cmd_compare(const std::vector<std::string>& dirs, const std::string& out) {
  if (dirs.size() < 2) {
    std::fprintf(stderr, "netfall compare: needs at least two run folders (got %zu)\n", dirs.size());
    return 2;
  }
  try {
    const report::Comparison c = report::load_comparison(dirs);
    std::fputs(report::comparison_text(c).c_str(), stdout);
    std::fflush(stdout);
    std::printf("\npage: %s\n", report::write_comparison_html(c, out).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "netfall compare: %s\n", e.what());
    return 4;
  }
}

}  // namespace nf::app
