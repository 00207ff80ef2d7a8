#pragma once
// The drawing of a run's frames that every exporter shares (run.xdmf, the .vtp series):
// the cells, the same in every frame, and the points of frame k (the nodes, then the
// blocks' vertices placed by the frame's body position and orientation).
#include <string>
#include <vector>

#include "io/run_file.h"

namespace nf {

// The cells every frame shares, and the blocks' vertices in their body frames.
struct FrameMesh {
  std::vector<int> topology;  // XDMF Mixed: 2 2 a b (line), 4 a b c (triangle), 1 a (vertex)
  std::vector<int> kind, element;
  std::vector<std::string> kind_names;
  int n = 0;           // cells
  int n_force = 0;     // the first n_force cells have a force in /frames (segments or bars)
  int n_topology = 0;  // entries of topology
  std::string force;   // the /frames dataset of those forces [N]
  // Blocks: their vertices (body frame, appended after the nodes) and owning body.
  std::vector<Vec3> body_vertex;
  std::vector<int> body_of_vertex;
};

// Cells: a 2-node line per drawn segment (or cable bar in older files) and post, a triangle
// per block face triangle (a sphere drawn as 8 x 16 facets); a vertex per node when there
// is nothing else. Element kinds by name: the segments' component kinds, "post", "block".
FrameMesh frame_mesh(const RunReader& r);
// The blocks' vertices in the world, every frame: (n_f, n_body_vertex, 3) [m].
std::vector<double> body_points(const RunReader& r, const FrameMesh& c);

}  // namespace nf
