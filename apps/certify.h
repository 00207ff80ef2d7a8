#pragma once
// `netfall render`, `netfall report` and `netfall certify`: thin glue over viz/ and
// reports/ (the core knows neither).
#include <string>
#include <vector>

namespace nf::app {

// window: "impact", "all" or "" (impact with a movie, else all); slow: the movie's
// real-time factor (0: automatic).
int cmd_render(const std::string& dir, const std::string& view, int every, const std::string& size, bool movie,
               const std::string& window, double slow, bool quiet);
// sensitivity: a sensitivity.json (netfall study sensitivity) to put in the dossier, or "".
int cmd_report(const std::string& dir, const std::string& test, const std::string& sensitivity);
// Makes a killed run's folder usable: run.h5 readable by every HDF5 tool (its whole frames
// kept), run.xdmf and, when the run wrote none, summary.json with status "killed".
int cmd_recover(const std::string& dir);
// Runs the scene's MEL or SEL protocol into out (default runs/<scene>_<test>), renders the
// key frames (first contact, maximum elongation, residual state) and a movie, and writes
// both dossiers.
int cmd_certify(const std::string& scene, const std::string& test, double energy, std::string out,
                const std::vector<std::string>& sets, bool force, bool quiet, bool movie,
                const std::string& sensitivity);

}  // namespace nf::app
