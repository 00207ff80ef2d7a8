#pragma once
// Camera presets and automatic framing, in plain geometry (no VTK): the barrier's own axes
// come from its first-frame nodes; a preset picks a view direction in those axes; the fit
// streams every point the frames will show into a box in camera axes, then places one
// camera that keeps all of it inside the picture for the whole movie.
#include <string>
#include <vector>

#include "base/types.h"

namespace nf::viz {

// The barrier's axes, from the first frame: centre [m], unit normal (pointing to where the
// boulder comes from), unit "along" (longest in-plane extent), the in-plane axis "up" (the
// world's up, against gravity, projected into the plane; for a net lying across gravity, as
// in a drop rig, the direction out of the rock face: `outward`), and the world's down (the
// scene's gravity): every view but top draws gravity straight down the page.
struct BarrierAxes {
  Vec3 centre = Vec3::Zero();
  Vec3 normal = Vec3::UnitY();
  Vec3 along = Vec3::UnitX();
  Vec3 up = Vec3::UnitZ();
  Vec3 down = -Vec3::UnitZ();  // unit, along the scene's gravity
  double size = 1;             // [m] diagonal of the nodes' bounding box (>= a small floor)
};

// nodes: first-frame node positions [m]; boulder_start: first-frame boulder centres [m];
// net: the nodes that span the barrier's plane (the ring nets' nodes, say: far anchors
// would tilt a fit through every node); fewer than three: every node. down: the scene's
// gravity (any length; zero: -z). outward: where the barrier stands out of its ground or
// rock face (its posts' base-to-head direction, say; zero: unknown), the side a camera
// looks from when the net lies across gravity.
BarrierAxes barrier_axes(const std::vector<Vec3>& nodes, const std::vector<Vec3>& boulder_start,
                         const std::vector<int>& net = {}, const Vec3& down = -Vec3::UnitZ(),
                         const Vec3& outward = Vec3::Zero());

// A view direction: unit vector from the scene to the camera, the camera's up, and the
// projection. The test's convention, as in the dossier's figures: gravity points straight
// down the page in front, side and iso (the camera's up is against gravity); top looks down
// along gravity.
//   front  horizontal, facing the barrier from the impact side (a net lying across gravity:
//          from where it stands out of its face, seeing the bag sag edge-on)
//   side   horizontal, along the barrier (the impact runs left to right, or down)
//   top    from above, against gravity
//   iso    from the impact side, raised and turned, looking down into the bag
struct ViewDirection {
  Vec3 to_camera = Vec3::UnitY();
  Vec3 up = Vec3::UnitZ();
  bool parallel = false;
};
// Throws std::runtime_error naming the presets for an unknown name.
ViewDirection view_direction(const BarrierAxes& axes, const std::string& name);
const std::vector<std::string>& view_names();

struct CameraPose {
  Vec3 position = Vec3::Zero(), focal = Vec3::Zero(), up = Vec3::UnitZ();
  bool parallel = false;
  double view_angle = 25;            // [deg] vertical, perspective
  double parallel_scale = 1;         // [m] half the view height, parallel
  double window_center[2] = {0, 0};  // off-axis shift (vtkCamera::SetWindowCenter)
  double view_height = 1;            // [m] height of the picture at the focal point
  double clip[2] = {0.01, 100};      // [m] near and far clipping distances from the camera
};

// Screen area the scene may use, in normalised device coordinates ([-1, 1] both ways):
// room is left for the title (top) and the colour legend (right).
struct ScreenArea {
  double x0 = -0.92, x1 = 0.70, y0 = -0.88, y1 = 0.74;
};

// Whether a boulder is in the scene: once it has left where it started, or from the start
// when it waits near the barrier (within half the barrier's size of the first-frame nodes'
// box). A boulder parked far away ("out of the scene until the impact launches it") is
// neither drawn nor framed.
class BoulderPresence {
 public:
  BoulderPresence(const std::vector<Vec3>& nodes0, const std::vector<Vec3>& bodies0);
  bool in_scene(size_t body, const Vec3& position) const;

 private:
  std::vector<Vec3> start_;
  std::vector<char> near_;
};

class CameraFit {
 public:
  CameraFit(const BarrierAxes& axes, const ViewDirection& view);
  // A point [m] (with a radius [m]: a sphere) to keep in view.
  void add(const Vec3& p, double radius = 0);
  bool empty() const { return empty_; }
  // The camera for a width x height picture. With nothing added, frames the axes' centre.
  CameraPose solve(int width, int height, const ScreenArea& area = {}) const;

 private:
  Vec3 origin_, right_, up_, back_;  // camera axes; back_ points to the camera
  bool parallel_;
  double size_;
  bool empty_ = true;
  double lo_[3], hi_[3];  // box in camera axes (right, up, back) [m]
};

}  // namespace nf::viz
