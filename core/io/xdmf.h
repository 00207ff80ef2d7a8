#pragma once
// run.xdmf: an XDMF 3 index over run.h5, so that ParaView (its Xdmf3 readers and the legacy
// XDMF reader) and meshio (meshio.xdmf.TimeSeriesReader) open a run as a time series.
//
// Both readers want each frame's arrays as whole HDF5 datasets (meshio reads no hyperslab),
// so run.h5 gets a group /xdmf of HDF5 virtual datasets, one per frame and array, that map
// rows of /frames/* without copying them (a few hundred bytes each):
//   /xdmf/points/<k>    (n_node + n_body_vertex, 3) f64 [m]: the nodes, then the blocks'
//                       vertices (/xdmf/body_points, the only data written here)
//   /xdmf/force/<k>     (n_cell) f32 [N]: each cell's force; NaN for posts and block faces
// and the cells, the same in every frame: /xdmf/topology (XDMF "Mixed": a 2-node line per
// segment and post, a triangle per block face triangle), /xdmf/element_kind (n_cell) i32
// indexing /xdmf/element_kind_names ("cable", "sliding_cable", "ring_net", "dissipator",
// "post", "block"), /xdmf/element (n_cell) i32: the element within its kind (bar, segment,
// ring, device, post, block). meshio takes the first frame's points as the mesh; every frame
// also carries the node attribute "position [m]" for readers that keep the mesh fixed.
#include <string>

namespace nf {

// Writes (replaces) /xdmf in the run file h5_path (a finished or recovered run: the file is
// opened for writing) and the index xdmf_path, which names the run file by its bare file
// name (so the folder can move; both must be in one folder). The index is written
// atomically. Throws std::runtime_error naming the file.
void write_xdmf(const std::string& xdmf_path, const std::string& h5_path);

}  // namespace nf
