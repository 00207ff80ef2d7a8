#pragma once
// The VTK scene of a run: built once from the run file's topology, then updated in place
// for each frame (point coordinates, force scalars, body and post placements, the time
// stamp); no actor is created after construction.
//
//   segments kind 0/1 (cable bars, sliding segments)  tubes, coloured by force
//   segments kind 3 (dissipators)                      thicker tubes, same colours
//   segments kind 2 (ring sides)                       closed polylines per ring, thin lines
//   posts                                              cylinders head-base, their diameter
//   anchors                                            small dark spheres
//   bodies                                             sphere or polyhedron mesh, placed;
//                                                      hidden while parked far away
//   text                                               scene name, t and phase (and the
//                                                      caller's note), legend [kN] with
//                                                      what its scale is
#include <array>
#include <memory>
#include <string>
#include <vector>

#include <vtkNew.h>
#include <vtkSmartPointer.h>

#include "camera.h"
#include "io/run_file.h"

class vtkActor;
class vtkFloatArray;
class vtkLookupTable;
class vtkPoints;
class vtkPolyData;
class vtkRenderer;
class vtkScalarBarActor;
class vtkTextActor;
class vtkTubeFilter;

namespace nf::viz {

// The smallest of 1, 1.5, 2, 2.5, 3, 4, 5, 6, 8 x 10^k (times 4 legend steps) at or above
// v > 0: round labels, never more than 1.5 times v.
double nice_ceil(double v);
// Decimals the legend labels of 0 .. max in four steps need.
int legend_decimals(double max);
// Perceptual colour scale (viridis) over [0, max]; above max: kAboveScale (red).
vtkSmartPointer<vtkLookupTable> force_lookup_table(double max);

// Left edge of the colour legend, as a fraction of the picture width (its right edge is at
// 0.985): wide enough for its title at the picture's font size. The scene keeps left of it.
double legend_left(int width, int height);

// The colour of forces above the scale's top (viridis ends in yellow; red reads as "more").
inline constexpr double kAboveScale[3] = {0.86, 0.16, 0.13};

struct SceneLook {
  double tension_max_kN = 1;       // top of the colour scale [kN]
  std::string scale_note;          // what the scale is ("colour: 0-50 kN, ..."), above the legend
  double view_height = 1;          // [m] height of the picture at the focal point (for sizes)
  int width = 1280, height = 720;  // [px]
  std::string title;               // scene name
  std::string view;                // preset name, shown in the corner
};

class RunScene {
 public:
  RunScene(const RunReader& run, vtkRenderer* renderer, const SceneLook& look);
  ~RunScene();
  RunScene(const RunScene&) = delete;
  RunScene& operator=(const RunScene&) = delete;

  // Reads frame k from the run file and updates the scene in place; note goes on the time
  // stamp's second line.
  void update(int k, const std::string& note = "");

 private:
  struct Post {
    int head, base;
    double diameter;
    vtkSmartPointer<vtkActor> actor;
  };
  struct Body {
    vtkSmartPointer<vtkActor> actor;
  };

  void build_segments(vtkRenderer* ren, double radius, double px);
  void build_posts(vtkRenderer* ren);
  void build_anchors(vtkRenderer* ren, double radius);
  void build_bodies(vtkRenderer* ren);
  void build_text(vtkRenderer* ren, const SceneLook& look);

  const RunReader& run_;
  int n_frames_ = 0;
  std::vector<std::string> phase_names_;

  // Per-frame buffers, sized once.
  std::vector<Vec3> x_;       // (n_node) [m]
  std::vector<float> force_;  // (n_seg) [N]

  vtkNew<vtkPoints> points_;  // every node, shared by the segment polydata
  vtkSmartPointer<vtkLookupTable> lut_;
  // Cells of each drawn group: the segment whose force colours the cell.
  std::vector<int> cable_seg_, device_seg_, ring_seg_;
  vtkNew<vtkPolyData> cables_, devices_, rings_;
  vtkNew<vtkFloatArray> cable_force_, device_force_, ring_force_;  // [kN]

  std::vector<int> anchor_nodes_;
  vtkNew<vtkPoints> anchor_points_;
  vtkNew<vtkPolyData> anchors_;

  std::vector<Post> posts_;
  std::vector<Body> bodies_;
  std::unique_ptr<BoulderPresence> presence_;

  vtkNew<vtkTextActor> title_, stamp_, corner_, scale_note_;
  vtkNew<vtkScalarBarActor> legend_;
  std::string corner_view_;
};

}  // namespace nf::viz
