#pragma once
// The dossier's charts (Qt Charts, rendered offscreen into any QPainter: an image for the
// HTML, the PDF page itself for vector output) and drawings (QPainter projections of the
// barrier from run.h5). Each returns a function that draws into a target rectangle; the
// Dossier must outlive it.
#include "document.h"

namespace nf::report {

// Largest node displacement along the impact vs time: one launch's window (with its key
// frames marked), or the whole run with the phase boundaries (L == nullptr).
DrawFn chart_elongation(const Dossier& d, const Launch* L);
// Sensor tension vs time over a launch window, sensors [first, first + count).
DrawFn chart_sensors(const Dossier& d, const Launch& L, int first, int count);
// h_R / h_N per launch against the category limits (and SEL's 70 %).
DrawFn chart_residual_heights(const Dossier& d);
// Largest post compression per launch against P_cr.
DrawFn chart_posts(const Dossier& d);
// Where each launch's energy went (net, dissipators, friction, damping, rebound, rest), as
// shares of what it brought in: one stacked bar per launch.
DrawFn chart_energy_split(const Dossier& d);
// Energy ledger terms at the phase ends (summary.json).
DrawFn chart_energy_phases(const Dossier& d);
// Kinetic energy of the blocks and the net from the frames.
DrawFn chart_kinetic(const Dossier& d);
// Device elongations at the end of the run, drawn where the devices are (front view).
DrawFn drawing_devices(const Dossier& d);
// The kit in its pre-test configuration: front and side views.
DrawFn drawing_kit(const Dossier& d);
// Side views at a launch's key frames.
DrawFn drawing_key_frames(const Dossier& d, const Launch& L);
// A PNG file, scaled to fit.
DrawFn image_file(const std::string& path);

// What a chart drew, series by series in the order drawn (bar series: each bar set), and
// what its legend lists, entry by entry: the two agree in every chart of the dossier.
struct ChartLegend {
  std::vector<std::string> drawn, listed;
};
// Draws f into a small image and returns the legend of each chart it drew (for the tests).
std::vector<ChartLegend> legends_of(const DrawFn& f);

// Aspect ratios (height / width) the drawings look best at.
double kit_aspect(const Dossier& d);
double key_frames_aspect(const Dossier& d, const Launch& L);
double devices_aspect(const Dossier& d);

}  // namespace nf::report
