#pragma once
// `netfall compare DIR_A DIR_B ...`: thin glue over reports/compare.h.
#include <string>
#include <vector>

namespace nf::app {

// Prints the side-by-side table of the run folders' headline results (differences to the
// first) and writes the HTML page with their time histories overlaid to out ("": ./compare.html;
// a folder: FOLDER/compare.html). Exit 0, 2 for fewer than two folders, 4 when a folder
// cannot be read (or is still being written) or the page cannot be written.
int cmd_compare(const std::vector<std::string>& dirs, const std::string& out);

}  // namespace nf::app
