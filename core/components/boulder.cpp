#include "components/boulder.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "base/format.h"

namespace nf::boulder {

Shape sphere(double radius) {
  Shape s;
  s.kind = Shape::kSphere;
  s.radius = radius;
  s.bound_radius = radius;
  s.volume = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  return s;
}

Shape polyhedron_from_planes(const std::vector<Vec3>& normal, const std::vector<double>& offset) {
  Shape s;
  s.kind = Shape::kPolyhedron;
  const int nf = static_cast<int>(normal.size());
  if (nf > Shape::kMaxFaces) throw std::logic_error("polyhedron_from_planes: more faces than Shape::kMaxFaces");
  const double scale = *std::max_element(offset.begin(), offset.end());
  const double tol = 1e-9 * scale;
  // Vertices: every triple of planes meeting in a point inside all the others.
  for (int a = 0; a < nf; ++a)
    for (int b = a + 1; b < nf; ++b)
      for (int c = b + 1; c < nf; ++c) {
        Mat3 A;
        A.row(0) = normal[a];
        A.row(1) = normal[b];
        A.row(2) = normal[c];
        if (std::abs(A.determinant()) < 1e-12) continue;
        const Vec3 p = A.inverse() * Vec3(offset[a], offset[b], offset[c]);
        bool inside = true;
        for (int k = 0; k < nf && inside; ++k) inside = normal[k].dot(p) <= offset[k] + tol;
        if (!inside) continue;
        bool dup = false;
        for (const Vec3& q : s.vertex) dup = dup || (q - p).norm() < 10 * tol;
        if (!dup) s.vertex.push_back(p);
      }
  // Faces: the vertices on each plane, ordered counter-clockwise about the outward normal.
  for (int k = 0; k < nf; ++k) {
    std::vector<int> on;
    Vec3 centre = Vec3::Zero();
    for (int v = 0; v < static_cast<int>(s.vertex.size()); ++v)
      if (std::abs(normal[k].dot(s.vertex[v]) - offset[k]) < 10 * tol) {
        on.push_back(v);
        centre += s.vertex[v];
      }
    if (on.size() < 3) continue;  // redundant plane: no face
    centre /= static_cast<double>(on.size());
    const Vec3 e1 = (s.vertex[on[0]] - centre).normalized();
    const Vec3 e2 = normal[k].cross(e1);
    std::sort(on.begin(), on.end(), [&](int p, int q) {
      const Vec3 dp = s.vertex[p] - centre, dq = s.vertex[q] - centre;
      return std::atan2(dp.dot(e2), dp.dot(e1)) < std::atan2(dq.dot(e2), dq.dot(e1));
    });
    s.normal.push_back(normal[k]);
    s.offset.push_back(offset[k]);
    s.face.push_back(on);
  }
  double r = 0;
  for (const Vec3& v : s.vertex) r = std::max(r, v.norm());
  s.bound_radius = r;
  Vec3 c;
  Mat3 I;
  mass_properties(s, s.volume, c, I);
  return s;
}

Shape etag_block(double edge, double bevel) {
  std::vector<Vec3> n;
  std::vector<double> d;
  const double h = edge / 2;
  for (int a = 0; a < 3; ++a)
    for (int sgn : {-1, 1}) {
      Vec3 v = Vec3::Zero();
      v[a] = sgn;
      n.push_back(v);
      d.push_back(h);
    }
  if (bevel > 0) {
    // Edge planes: |x_a| + |x_b| <= L (1 - bevel).
    for (int a = 0; a < 3; ++a)
      for (int b = a + 1; b < 3; ++b)
        for (int sa : {-1, 1})
          for (int sb : {-1, 1}) {
            Vec3 v = Vec3::Zero();
            v[a] = sa;
            v[b] = sb;
            n.push_back(v.normalized());
            d.push_back(edge * (1 - bevel) / std::sqrt(2.0));
          }
    // Corner planes: |x| + |y| + |z| <= L (1.5 - 2 bevel).
    for (int sx : {-1, 1})
      for (int sy : {-1, 1})
        for (int sz : {-1, 1}) {
          n.push_back(Vec3(sx, sy, sz).normalized());
          d.push_back(edge * (1.5 - 2 * bevel) / std::sqrt(3.0));
        }
  }
  return polyhedron_from_planes(n, d);
}

void mass_properties(const Shape& s, double& volume, Vec3& centroid, Mat3& inertia) {
  if (s.kind == Shape::kSphere) {
    volume = s.volume;
    centroid.setZero();
    inertia = Mat3::Identity() * (0.4 * volume * s.radius * s.radius);
    return;
  }
  // Tetrahedra from an interior point to each face triangle (fan), unit density.
  Vec3 o = Vec3::Zero();
  for (const Vec3& v : s.vertex) o += v;
  o /= static_cast<double>(s.vertex.size());
  double V = 0;
  Vec3 m1 = Vec3::Zero();
  Mat3 C = Mat3::Zero();  // second moment about o: integral of r r^T
  for (const auto& f : s.face)
    for (size_t i = 1; i + 1 < f.size(); ++i) {
      const Vec3 a = s.vertex[f[0]] - o, b = s.vertex[f[i]] - o, c = s.vertex[f[i + 1]] - o;
      const double v = a.dot(b.cross(c)) / 6.0;
      V += v;
      m1 += v * (a + b + c) / 4.0;
      const Vec3 sum = a + b + c;
      C += v / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + sum * sum.transpose());
    }
  volume = V;
  const Vec3 g = m1 / V;  // relative to o
  centroid = o + g;
  C -= V * g * g.transpose();  // parallel axis: move to the centroid
  inertia = Mat3::Identity() * C.trace() - C;
}

void build(Table& root, ModelBuilder& b) {
  for (Table& t : root.tables("boulder")) {
    const std::string name = t.req_string("name");
    const std::string kind = t.choice("shape", "sphere", {"sphere", "etag"});
    Shape shape;
    if (kind == "sphere") {
      shape = sphere(t.req_number("radius", Range::closed(1e-3, 100)));  // [m]
    } else {
      const double edge = t.req_number("edge", Range::closed(1e-3, 100));    // [m] L_ext
      const double bevel = t.number("bevel", 0.2, {0, 0.45, false, false});  // [-]
      shape = etag_block(edge, bevel);
      shape.edge = edge;
      shape.bevel = bevel;
    }
    const double mass = t.req_number("mass", Range::positive());                        // [kg]
    const Vec3 x = t.req_vec3("position");                                              // [m]
    const Vec3 v = t.vec3("velocity", Vec3::Zero(), Range::closed(-1000, 1000));        // [m/s]
    const Vec3 w = t.vec3("angular_velocity", Vec3::Zero(), Range::closed(-1e4, 1e4));  // [rad/s]
    const Vec3 rot = t.vec3("rotation", Vec3::Zero());                                  // [deg] x, y, z
    t.finish();
    if (t.failed()) {  // reported: build nothing from a bad table
      b.failed_table("boulder", name);
      continue;
    }
    if (!b.claim_name(t, "name", "boulder", name)) continue;

    double vol;
    Vec3 c;
    Mat3 I;
    mass_properties(shape, vol, c, I);
    // Body frame: centre of mass at the origin, axes along the principal axes.
    const Mat3 Im = I * (mass / vol);
    Mat3 P = Mat3::Identity();
    Vec3 principal = Im.diagonal();
    const double off = (Im - Mat3(Im.diagonal().asDiagonal())).norm();
    // Already principal (symmetric shapes): keep the scene's axes.
    if (off > 1e-12 * Im.trace()) {
      Eigen::SelfAdjointEigenSolver<Mat3> eig(Im);
      P = eig.eigenvectors();
      if (P.determinant() < 0) P.col(0) = -P.col(0);
      principal = eig.eigenvalues();
    }
    if (shape.kind == Shape::kPolyhedron) {
      for (Vec3& p : shape.vertex) p = P.transpose() * (p - c);
      for (size_t k = 0; k < shape.normal.size(); ++k) {
        const Vec3 nk = P.transpose() * shape.normal[k];
        shape.offset[k] -= shape.normal[k].dot(c);
        shape.normal[k] = nk;
      }
    }
    const double d2r = std::numbers::pi / 180;
    const Quat q =
        Quat(Eigen::AngleAxisd(rot.z() * d2r, Vec3::UnitZ()) * Eigen::AngleAxisd(rot.y() * d2r, Vec3::UnitY()) *
             Eigen::AngleAxisd(rot.x() * d2r, Vec3::UnitX())) *
        Quat(P);
    Bodies& B = b.m.bodies;
    B.mass.push_back(mass);
    B.inertia.push_back(principal);
    B.shape.push_back(std::move(shape));
    B.x0.push_back(x);
    B.v0.push_back(v);
    B.w0.push_back(w);
    B.q0.push_back(q.normalized());
    B.name.push_back(name);
  }
}

int count(const Model& m) { return m.bodies.size(); }

void describe(const Model& m, std::vector<KitRow>& rows) {
  const Bodies& B = m.bodies;
  for (int b = 0; b < B.size(); ++b) {
    const Shape& s = B.shape[b];
    KitRow row{"Block", B.name[b], "1", ""};
    if (s.edge > 0) {
      row.spec = "ETAG block (polyhedron), L_ext = " + fmt::m(s.edge, 2) + ", bevel ratio " + fmt::fixed(s.bevel, 2);
      row.values = {{"edge_m", s.edge}, {"bevel", s.bevel}, {"min_size_m", s.edge}};
    } else if (s.kind == Shape::kSphere) {
      row.spec = "sphere, r = " + fmt::m(s.radius, 2);
      row.values = {{"radius_m", s.radius}, {"min_size_m", 2 * s.radius}};
    } else {
      row.spec = "polyhedron, " + std::to_string(s.face.size()) + " faces";
    }
    row.spec += ", m = " + fmt::kg(B.mass[b]) + ", V = " + fmt::sig(s.volume, 3) + " m\u00b3 (" +
                fmt::sig(B.mass[b] / s.volume, 4) + " kg/m\u00b3)";
    row.values.push_back({"mass_kg", B.mass[b]});
    row.values.push_back({"volume_m3", s.volume});
    rows.push_back(row);
  }
}

int sensor_find(const Model& m, Table& t, std::string& target) {
  const std::string name = t.req_string("boulder");
  target = "boulder '" + name + "'";
  for (int b = 0; b < m.bodies.size(); ++b)
    if (m.bodies.name[b] == name) return b;
  return -1;
}

double sensor_read(const Model& m, const State& s, int b) {
  if (!s.active[b]) return 0.0;
  return (s.bf[b] - (m.has(kGravity) ? Vec3(m.bodies.mass[b] * m.gravity) : Vec3::Zero())).norm();
}

}  // namespace nf::boulder
