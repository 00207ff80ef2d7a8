#pragma once
// netfall export --csv: a run's time histories as tidy CSV files, for users who do not read
// HDF5 (a spreadsheet, pandas, R). One file per kind, one observation per row, the unit of
// every column in its header:
//   sensors.csv   time [s], sensor, kind, value [N]            (at output.force_rate)
//   devices.csv   time [s], device, elongation [m]             (at output.frame_rate)
//   anchors.csv   time [s], anchor, Fx [N], Fy [N], Fz [N], |F| [N]
//   energy.csv    time [s], phase, one column per ledger term [J]
//   phases.csv    phase, type, start [s], end [s], steps
// Names are quoted as CSV requires (RFC 4180); numbers are written in full precision.
#include <string>
#include <vector>

namespace nf {

// Writes the files into out_dir (created if missing; each file written atomically, only
// these names replaced) from the run file h5_path. Returns the paths written. Throws
// std::runtime_error naming the file.
std::vector<std::string> export_csv(const std::string& h5_path, const std::string& out_dir);

// The files `netfall export` writes into a run folder's export/: these CSV files, run.pvd
// and vtk/frame_NNNNN.vtp. run --force removes them with the run's other files (an old
// export would describe another run); anything else in export/ stays.
inline constexpr const char* kExportFiles[] = {"sensors.csv", "devices.csv", "anchors.csv",
                                               "energy.csv",  "phases.csv",  "run.pvd"};
void remove_export_files(const std::string& run_dir);
// A name export --vtk writes into vtk/: frame_NNNNN.vtp.
bool is_vtk_frame(const std::string& file_name);

}  // namespace nf
