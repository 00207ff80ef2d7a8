#include "measures/barrier.h"

#include <algorithm>
#include <cmath>

namespace nf::measures {

Vec3 impact_direction(const Model& m) {
  if (m.measures.direction.norm() > 0) return m.measures.direction;
  for (const Phase& p : m.phases)
    if (p.type == PhaseType::kImpact && p.launch_velocity.norm() > 0) return p.launch_velocity.normalized();
  if (m.bodies.size() > 0 && m.bodies.v0[0].norm() > 0) return m.bodies.v0[0].normalized();
  if (m.gravity.norm() > 0) return m.gravity.normalized();
  return -Vec3::UnitZ();
}

namespace {

// Distance from p to segment a-b.
double seg_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double dd = d.squaredNorm();
  const double t = dd > 0 ? std::clamp((p - a).dot(d) / dd, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

}  // namespace

double barrier_height(const Model& m, const std::vector<Vec3>& x, const Vec3& dir) {
  const MeasureSpec& ms = m.measures;
  if (ms.upper.empty() || ms.lower.empty()) return NAN;
  // Everything is projected on the plane normal to the impact ("normal to the slope").
  auto flat = [&](const Vec3& p) { return Vec3(p - p.dot(dir) * dir); };
  // The module's extent along the barrier axis (between its two bounding points).
  Vec3 axis = Vec3::Zero();
  double lo = -kInf, hi = kInf;
  if (ms.span_a >= 0 && ms.span_b >= 0) {
    const Vec3 a = flat(x[ms.span_a]), b = flat(x[ms.span_b]);
    axis = (b - a).normalized();
    lo = std::min(a.dot(axis), b.dot(axis));
    hi = std::max(a.dot(axis), b.dot(axis));
  }
  double h = kInf;
  for (const auto& up : ms.upper)
    for (int u : up) {
      const Vec3 p = flat(x[u]);
      if (axis.norm() > 0 && (p.dot(axis) < lo || p.dot(axis) > hi)) continue;
      for (const auto& low : ms.lower)
        for (size_t k = 0; k + 1 < low.size(); ++k)
          h = std::min(h, seg_distance(p, flat(x[low[k]]), flat(x[low[k + 1]])));
    }
  return std::isfinite(h) ? h : NAN;
}

double max_deflection(const std::vector<Vec3>& x, const std::vector<Vec3>& ref, const Vec3& dir,
                      const std::vector<uint8_t>& skip) {
  double d = 0;
  for (size_t i = 0; i < x.size(); ++i)
    if (skip.empty() || !skip[i]) d = std::max(d, (x[i] - ref[i]).dot(dir));
  return d;
}

}  // namespace nf::measures
