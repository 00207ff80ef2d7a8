// Camera presets and framing. See camera.h.
#include "camera.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace nf::viz {
namespace {

// v with its component along n removed, normalised; zero if nearly parallel to n.
Vec3 perp(const Vec3& v, const Vec3& n) {
  Vec3 p = v - v.dot(n) * n;
  const double len = p.norm();
  return len > 0.3 * v.norm() ? Vec3(p / len) : Vec3(Vec3::Zero());
}

// Flips v so that its largest component is positive.
Vec3 dominant_positive(const Vec3& v) {
  int i = 0;
  v.cwiseAbs().maxCoeff(&i);
  return v[i] < 0 ? Vec3(-v) : v;
}

// Extent of the nodes along unit direction d [m].
double extent(const std::vector<Vec3>& nodes, const Vec3& d) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec3& p : nodes) {
    lo = std::min(lo, p.dot(d));
    hi = std::max(hi, p.dot(d));
  }
  return nodes.empty() ? 0 : hi - lo;
}

}  // namespace

BarrierAxes barrier_axes(const std::vector<Vec3>& all_nodes, const std::vector<Vec3>& boulder_start,
                         const std::vector<int>& net, const Vec3& down, const Vec3& outward) {
  BarrierAxes a;
  a.down = down.allFinite() && down.norm() > 0 ? Vec3(down.normalized()) : Vec3(-Vec3::UnitZ());
  const Vec3 world_up = -a.down;
  // The plane from the net's nodes, the centre and size from all of them.
  std::vector<Vec3> nodes;
  for (int i : net)
    if (i >= 0 && i < static_cast<int>(all_nodes.size())) nodes.push_back(all_nodes[static_cast<size_t>(i)]);
  if (nodes.size() < 3) nodes = all_nodes;
  if (all_nodes.empty()) {
    if (!boulder_start.empty()) a.centre = boulder_start[0];
    return a;
  }
  Vec3 lo = all_nodes[0], hi = all_nodes[0], c = Vec3::Zero();
  for (const Vec3& p : all_nodes) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  for (const Vec3& p : nodes) c += p;
  c /= static_cast<double>(nodes.size());
  a.centre = 0.5 * (lo + hi);
  a.size = std::max((hi - lo).norm(), 0.1);

  // Normal: the direction of least spread (plane fit). A line of nodes (a post, one
  // dissipator) has no plane: take the world axis most across it, preferring y (the
  // barrier scenes' upstream axis).
  Mat3 cov = Mat3::Zero();
  for (const Vec3& p : nodes) cov += (p - c) * (p - c).transpose();
  Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
  const Vec3 l = eig.eigenvalues();  // ascending
  Vec3 principal = eig.eigenvectors().col(2);
  Vec3 n;
  if (l[2] <= 1e-12) {
    n = Vec3::UnitY();
    principal = Vec3::UnitX();
  } else if (l[1] <= 1e-6 * l[2]) {
    n = Vec3::Zero();
    for (const Vec3& cand : {Vec3(Vec3::UnitY()), Vec3(Vec3::UnitX()), Vec3(Vec3::UnitZ())}) {
      n = perp(cand, principal);
      if (n.squaredNorm() > 0) break;
    }
  } else {
    n = eig.eigenvectors().col(0).normalized();
  }
  // The normal points to where the boulder starts, else its largest component is positive.
  n = dominant_positive(n);
  if (!boulder_start.empty()) {
    Vec3 b = Vec3::Zero();
    for (const Vec3& p : boulder_start) b += p;
    b /= static_cast<double>(boulder_start.size());
    const double side = (b - a.centre).dot(n);
    if (std::abs(side) > 1e-9 * a.size && side < 0) n = -n;
  }
  a.normal = n;

  // Along: a world axis in the plane when one spans nearly as much as the principal
  // direction (square nets have no principal direction), else the principal direction.
  Vec3 along = perp(principal, n);
  if (along.squaredNorm() == 0) along = perp(Vec3::UnitX(), n);
  const double principal_extent = extent(nodes, along);
  double best = -1;
  Vec3 best_axis = Vec3::Zero();
  for (const Vec3& cand : {Vec3(Vec3::UnitX()), Vec3(Vec3::UnitY()), Vec3(Vec3::UnitZ())}) {
    const Vec3 d = perp(cand, n);
    if (d.squaredNorm() == 0 || std::abs(d.dot(cand)) < 0.95) continue;  // not in the plane
    const double e = extent(nodes, d);
    if (e > best + 1e-9 * a.size) {
      best = e;
      best_axis = d;
    }
  }
  if (best >= 0.9 * principal_extent && best_axis.squaredNorm() > 0) along = best_axis;
  a.along = dominant_positive(along);

  // In-plane up: the world's up in the plane; a net lying across gravity (a drop rig) takes
  // the direction out of its face, else the in-plane axis across "along".
  a.up = perp(world_up, n);
  if (a.up.squaredNorm() == 0 && outward.allFinite() && outward.norm() > 0) a.up = perp(outward.normalized(), n);
  if (a.up.squaredNorm() == 0) a.up = n.cross(a.along).normalized();
  return a;
}

const std::vector<std::string>& view_names() {
  static const std::vector<std::string> names = {"front", "side", "top", "iso"};
  return names;
}

ViewDirection view_direction(const BarrierAxes& a, const std::string& name) {
  ViewDirection v;
  const Vec3 up = -a.down;  // the world's up: the camera's up in every view but top
  // Screen-up for a camera direction: the first candidate across the view.
  auto up_for = [&](const Vec3& to_camera, std::initializer_list<Vec3> candidates) {
    for (const Vec3& cand : candidates) {
      const Vec3 u = perp(cand, to_camera);
      if (u.squaredNorm() > 0) return u;
    }
    for (const Vec3& cand : {a.up, a.along, Vec3(Vec3::UnitX()), Vec3(Vec3::UnitY()), Vec3(Vec3::UnitZ())}) {
      const Vec3 u = perp(cand, to_camera);
      if (u.squaredNorm() > 0) return u;
    }
    return Vec3(Vec3::UnitZ());
  };
  // Facing the barrier horizontally from the impact side; a net lying across gravity is
  // faced from where it stands out of its face (a.up is then horizontal).
  Vec3 face = perp(a.normal, up);
  if (face.squaredNorm() == 0) face = perp(a.up, up);
  if (face.squaredNorm() == 0) face = perp(a.along.cross(up), up);
  if (name == "front") {
    v.to_camera = face;
    v.up = up_for(face, {up});
    v.parallel = true;
  } else if (name == "side") {
    // Along the barrier, horizontal; from the end that makes the impact run left to right
    // (screen-right is up x to_camera), else from the +along end (as the dossier's figure).
    Vec3 s = perp(a.along, up);
    if (s.squaredNorm() == 0) s = perp(face.cross(up), up);
    const double run = up.cross(s).dot(-a.normal);
    if (std::abs(run) > 1e-6)
      s = run > 0 ? s : Vec3(-s);
    else
      s = dominant_positive(s);
    v.to_camera = s;
    v.up = up_for(s, {up});
    v.parallel = true;
  } else if (name == "top") {
    // From above: the impact side up the page, or for a net lying across gravity its face's
    // outward direction (its ground or rock face at the bottom, as a front view of a field
    // barrier).
    v.to_camera = up;
    v.up = up_for(up, {a.normal, a.up});
    v.parallel = true;
  } else if (name == "iso") {
    // From the impact side, 30 degrees off the net's plane, tilted towards the net's in-plane
    // up and turned 25 degrees along it: the camera looks down into the bag, which hangs
    // below the net in the perspective (a drop rig: 30 degrees above the net, in front of its
    // face; a field barrier: above its top, about 50 degrees above the horizon). Steeper, the
    // bag hides under the net it hangs from.
    const double beta = 30 * std::numbers::pi / 180, az = 25 * std::numbers::pi / 180;
    v.to_camera =
        (std::sin(beta) * a.normal + std::cos(beta) * (std::cos(az) * a.up + std::sin(az) * a.along)).normalized();
    v.up = up_for(v.to_camera, {up, a.up});
    v.parallel = false;
  } else {
    std::string list;
    for (const auto& n : view_names()) list += (list.empty() ? "" : ", ") + n;
    throw std::runtime_error("unknown view \"" + name + "\" (expected one of: " + list + ")");
  }
  return v;
}

BoulderPresence::BoulderPresence(const std::vector<Vec3>& nodes0, const std::vector<Vec3>& bodies0)
    : start_(bodies0), near_(bodies0.size(), 0) {
  if (nodes0.empty()) {
    near_.assign(bodies0.size(), 1);
    return;
  }
  Vec3 lo = nodes0[0], hi = nodes0[0];
  for (const Vec3& p : nodes0) {
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double size = std::max((hi - lo).norm(), 0.1);
  for (size_t i = 0; i < bodies0.size(); ++i) {
    const Vec3& b = bodies0[i];
    const Vec3 out = (lo - b).cwiseMax(b - hi).cwiseMax(Vec3::Zero());
    near_[i] = b.allFinite() && out.norm() <= 0.5 * size;
  }
}

bool BoulderPresence::in_scene(size_t body, const Vec3& p) const {
  if (body >= start_.size()) return true;
  return p.allFinite() && (near_[body] || (p - start_[body]).norm() > 1e-9);
}

CameraFit::CameraFit(const BarrierAxes& axes, const ViewDirection& view)
    : origin_(axes.centre), parallel_(view.parallel), size_(axes.size) {
  back_ = view.to_camera.normalized();
  up_ = (view.up - view.up.dot(back_) * back_).normalized();
  right_ = up_.cross(back_);
  for (int i = 0; i < 3; ++i) {
    lo_[i] = std::numeric_limits<double>::infinity();
    hi_[i] = -lo_[i];
  }
}

void CameraFit::add(const Vec3& p, double radius) {
  if (!p.allFinite()) return;
  const Vec3 q = p - origin_;
  const double c[3] = {q.dot(right_), q.dot(up_), q.dot(back_)};
  for (int i = 0; i < 3; ++i) {
    lo_[i] = std::min(lo_[i], c[i] - radius);
    hi_[i] = std::max(hi_[i], c[i] + radius);
  }
  empty_ = false;
}

CameraPose CameraFit::solve(int width, int height, const ScreenArea& area) const {
  double lo[3], hi[3];
  for (int i = 0; i < 3; ++i) {
    lo[i] = empty_ ? -0.5 * size_ : lo_[i];
    hi[i] = empty_ ? 0.5 * size_ : hi_[i];
    // A flat or degenerate box still needs a size to frame.
    const double floor = 0.02 * size_;
    if (hi[i] - lo[i] < floor) {
      const double m = 0.5 * (lo[i] + hi[i]);
      lo[i] = m - 0.5 * floor;
      hi[i] = m + 0.5 * floor;
    }
  }
  const double aspect = static_cast<double>(width) / std::max(height, 1);
  const double tx = area.x1 - area.x0, ty = area.y1 - area.y0;  // NDC spans available
  const double cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]), cz = 0.5 * (lo[2] + hi[2]);
  const double depth = hi[2] - lo[2];

  CameraPose pose;
  pose.parallel = parallel_;
  double zc = 0;                        // camera depth along back_ [m]
  double content_x = 0, content_y = 0;  // NDC centre of the content, before the shift
  if (parallel_) {
    const double s = std::max({(hi[0] - lo[0]) / (aspect * tx), (hi[1] - lo[1]) / ty, 1e-3 * size_});
    pose.parallel_scale = s;
    pose.view_height = 2 * s;
    zc = hi[2] + std::max(depth, size_);
  } else {
    const double tan_v = std::tan(0.5 * pose.view_angle * std::numbers::pi / 180);
    const double tan_h = aspect * tan_v;
    // NDC bounds of the box corners seen from depth z.
    auto bounds = [&](double z, double& x0, double& x1, double& y0, double& y1) {
      x0 = y0 = std::numeric_limits<double>::infinity();
      x1 = y1 = -x0;
      for (int k = 0; k < 8; ++k) {
        const double x = (k & 1) ? hi[0] : lo[0], y = (k & 2) ? hi[1] : lo[1];
        const double d = z - ((k & 4) ? hi[2] : lo[2]);
        const double X = (x - cx) / (d * tan_h), Y = (y - cy) / (d * tan_v);
        x0 = std::min(x0, X);
        x1 = std::max(x1, X);
        y0 = std::min(y0, Y);
        y1 = std::max(y1, Y);
      }
    };
    auto fits = [&](double z) {
      double x0, x1, y0, y1;
      bounds(z, x0, x1, y0, y1);
      return x1 - x0 <= tx && y1 - y0 <= ty;
    };
    // The nearest camera that fits: the spans shrink as the camera backs away.
    double near = hi[2] + 1e-6 * size_, far = hi[2] + size_;
    while (!fits(far)) far = hi[2] + 2 * (far - hi[2]);
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (near + far);
      (fits(mid) ? far : near) = mid;
    }
    zc = far;
    double x0, x1, y0, y1;
    bounds(zc, x0, x1, y0, y1);
    content_x = 0.5 * (x0 + x1);
    content_y = 0.5 * (y0 + y1);
    pose.view_height = 2 * (zc - cz) * tan_v;
  }
  // Move the content's centre onto the centre of the usable area (an off-axis shift, so
  // the perspective does not change).
  pose.window_center[0] = -(0.5 * (area.x0 + area.x1) - content_x);
  pose.window_center[1] = -(0.5 * (area.y0 + area.y1) - content_y);
  // Clip at the framed box with room to spare (a fixed range: bounds of an unstable run's
  // last frames must not disturb it).
  const double margin = 0.5 * size_ + 0.25 * depth;
  pose.clip[1] = zc - lo[2] + margin;
  pose.clip[0] = std::max(zc - hi[2] - margin, 1e-3 * pose.clip[1]);
  pose.focal = origin_ + cx * right_ + cy * up_ + cz * back_;
  pose.position = origin_ + cx * right_ + cy * up_ + zc * back_;
  pose.up = up_;
  return pose;
}

}  // namespace nf::viz
