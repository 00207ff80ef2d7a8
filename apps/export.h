#pragma once
// netfall export: a run folder's data for tools that do not read HDF5.
#include <string>

namespace nf::app {

// DIR/export/ (or out): --csv the time histories (core/io/export_csv.h), --vtk the frames
// as a .pvd series of .vtp files (viz/export_vtk.h); at least one of them.
int cmd_export(const std::string& dir, bool csv, bool vtk, int every, const std::string& out);

}  // namespace nf::app
