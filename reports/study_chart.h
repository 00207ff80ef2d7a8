#pragma once
// The accuracy study's chart: error against wall time (both logarithmic), one marker per
// setting coloured by group, the Pareto front drawn through its settings, the settings
// that did not complete listed along the top. Drawn with QPainter offscreen into a PNG.
#include <string>
#include <vector>

#include "studies/accuracy.h"

namespace nf::report {

// Throws std::runtime_error when the PNG cannot be written.
void write_accuracy_chart(const std::vector<study::Outcome>& rows, const std::string& title,
                          const std::string& png_path);

}  // namespace nf::report
