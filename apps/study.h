#pragma once
// `netfall study accuracy`: thin glue over core/studies (the sweep) and reports/ (the chart).
#include <string>
#include <vector>

namespace nf::app {

// Runs the scene under the default accuracy sweep (restricted to the groups in only, when
// given) and writes DIR/accuracy.csv, accuracy.json and accuracy.png (DIR default:
// runs/<scene>_accuracy). recompute: no run, DIR/accuracy.json's table re-read and its
// errors, front and files written again.
int cmd_study_accuracy(const std::string& scene, std::string out, const std::vector<std::string>& sets,
                       const std::vector<std::string>& only, bool force, bool quiet, bool recompute);

}  // namespace nf::app
