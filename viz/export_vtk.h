#pragma once
// netfall export --vtk: a run's frames as a ParaView .pvd series of VTK XML PolyData files
// (vtk/frame_NNNNN.vtp), for users who do not read HDF5 or XDMF. Each file holds the
// frame's points (the nodes, then the blocks' vertices), the cells of core/io/frame_mesh.h
// (lines for segments and posts, triangles for the blocks), the cell arrays "force [N]"
// (NaN where a cell carries none), "element_kind" and "element", and the field array
// "element_kind_names"; run.pvd lists them with their times.
#include <string>
#include <vector>

namespace nf::viz {

// Writes out_dir/vtk/frame_NNNNN.vtp for every every-th frame (and the last) and
// out_dir/run.pvd, from the run file h5_path. Replaces only files of those names. Returns
// the number of frames written. Throws std::runtime_error naming the file.
int export_vtk(const std::string& h5_path, const std::string& out_dir, int every = 1);

}  // namespace nf::viz
