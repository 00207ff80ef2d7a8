#pragma once
// `netfall study accuracy` and `netfall study sensitivity`: thin glue over core/studies (the
// runs) and reports/ (the chart).
#include <string>
#include <vector>

namespace nf::app {

// Runs the scene under the default accuracy sweep (restricted to the groups in only, when
// given) and writes DIR/accuracy.csv, accuracy.json and accuracy.png (DIR default:
// runs/<scene>_accuracy). recompute: no run, DIR/accuracy.json's table re-read and its
// errors, front and files written again.
int cmd_study_accuracy(const std::string& scene, std::string out, const std::vector<std::string>& sets,
                       const std::vector<std::string>& only, bool force, bool quiet, bool recompute, int replicates);

// Runs the scene as it stands and once per [[sensitivity]] entry (those named in only,
// when given) and writes DIR/sensitivity.csv and sensitivity.json (DIR default:
// runs/<scene>_sensitivity), the table `netfall report --sensitivity` puts in the dossier.
int cmd_study_sensitivity(const std::string& scene, std::string out, const std::vector<std::string>& sets,
                          const std::vector<std::string>& only, bool force, bool quiet);

}  // namespace nf::app
