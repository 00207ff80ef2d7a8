// Boulder contact (core/contact/contact.*): the depth of a segment in a convex body (the
// upper envelope of its face planes), a sphere pressed on a cable's middle and on a lone
// node (penalty k times the depth, split by the lever rule, equal and opposite), and the
// [contact] keys checked.
#include "contact/contact.h"

#include <gtest/gtest.h>

#include <cmath>

#include "components/boulder.h"
#include "model/state.h"
#include "procedures/runner.h"
#include "scene_snippets.h"
#include "step/step.h"
#include "unit/kind_test_common.h"

namespace nf {
namespace {

TEST(Contact, SegmentDepthInACube) {
  const Shape cube = boulder::etag_block(2.0, 0.0);  // |x|, |y|, |z| <= 1
  double t = -1;
  Vec3 N;
  // A segment through the cube along x at z = 0.5: deepest where it is furthest from every
  // face, 0.5 inside the top face (depth = max_k (n_k.p - d_k) = -0.5).
  double phi = contact::segment_depth(cube, Vec3(-3, 0, 0.5), Vec3(3, 0, 0.5), t, N);
  EXPECT_NEAR(phi, -0.5, 1e-12);
  EXPECT_NEAR(N.z(), 1.0, 1e-12);
  // One outside the cube: positive.
  phi = contact::segment_depth(cube, Vec3(-3, 0, 1.2), Vec3(3, 0, 1.2), t, N);
  EXPECT_NEAR(phi, 0.2, 1e-12);
  // A segment ending inside: its deepest point is its inner end, depth -0.7 (0.7 from x = 1).
  phi = contact::segment_depth(cube, Vec3(3, 0, 0), Vec3(0.3, 0, 0), t, N);
  EXPECT_NEAR(phi, -0.7, 1e-12);
  EXPECT_NEAR(t, 1.0, 1e-12);
}

std::string scene(const std::string& contact_keys) {
  return R"(
[solver]
dt = 1e-5
gravity = [0.0, 0.0, 0.0]

[[point]]
name = "a"
position = [-1.0, 0.0, 0.0]
mass = 1.0

[[point]]
name = "b"
position = [1.0, 0.0, 0.0]
mass = 1.0

[[point]]
name = "lone"
position = [5.0, 0.0, 0.0]
mass = 1.0

[[cable]]
name = "c"
points = ["a", "b"]
diameter = 0.01

[[boulder]]
name = "ball"
shape = "sphere"
radius = 0.5
mass = 100.0
position = [0.5, 0.0, 0.49]

[contact]
)" + contact_keys +
         R"(

[[phase]]
name = "p"
duration = 0.001
)";
}

// Midpoint-rule integrals of psi^2, psi n and psi n t along the segment, from the body's
// own depth (the largest face-plane distance; a sphere's radius minus the distance).
contact::LinePenetration brute(const Shape& sh, const Vec3& a, const Vec3& b) {
  contact::LinePenetration r;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double t = (i + 0.5) / n;
    const Vec3 x = a + t * (b - a);
    double psi;
    Vec3 nrm;
    if (sh.kind == Shape::kSphere) {
      psi = sh.radius - x.norm();
      nrm = x.normalized();
    } else {
      int k = 0;
      for (int j = 1; j < static_cast<int>(sh.normal.size()); ++j)
        if (sh.normal[j].dot(x) - sh.offset[j] > sh.normal[k].dot(x) - sh.offset[k]) k = j;
      psi = sh.offset[k] - sh.normal[k].dot(x);
      nrm = sh.normal[k];
    }
    if (psi <= 0) continue;
    r.e += psi * psi / n;
    r.g0 += psi / n * nrm;
    r.g1 += psi * t / n * nrm;
  }
  return r;
}

// Segments through, along and across a block and a sphere: the closed forms against brute
// force integration.
TEST(Contact, LineIntegralsMatchQuadrature) {
  Shape sphere;
  sphere.kind = Shape::kSphere;
  sphere.radius = 0.5;
  const Shape block = boulder::etag_block(1.0, 0.2);
  const Vec3 cases[][2] = {{{-1, 0.1, 0.3}, {1, -0.2, 0.45}},   {{-0.2, 0.1, 0.45}, {0.3, -0.1, 0.47}},
                           {{-2, 0.3, -0.1}, {0.1, 0.2, 0.2}},  {{0.05, 0.02, -0.4}, {0.02, 0.01, 0.4}},
                           {{-0.9, 0.0, 0.0}, {0.9, 0.0, 0.0}}, {{0.3, 0.3, 0.3}, {0.6, 0.6, -0.3}}};
  for (const Shape* sh : {static_cast<const Shape*>(&sphere), &block})
    for (const auto& c : cases) {
      contact::LinePenetration r;
      const bool in = sh->kind == Shape::kSphere ? contact::sphere_line(sh->radius, c[0], c[1], r)
                                                 : contact::polyhedron_line(*sh, c[0], c[1], r);
      const contact::LinePenetration q = brute(*sh, c[0], c[1]);
      EXPECT_EQ(in, q.e > 0) << c[0].transpose() << " / " << c[1].transpose();
      const double depth = std::sqrt(q.e);  // [m] an rms depth: the scale of g0 and g1
      EXPECT_NEAR(r.e, q.e, 1e-5 * q.e) << c[0].transpose() << " / " << c[1].transpose();
      EXPECT_NEAR((r.g0 - q.g0).norm(), 0.0, 1e-5 * depth) << c[0].transpose();
      EXPECT_NEAR((r.g1 - q.g1).norm(), 0.0, 1e-5 * depth) << c[0].transpose();
    }
}

// The contact's forces on a segment's nodes and its force and torque on the body are the
// gradient of its energy: central differences of contact_elastic against them, for a block
// turned off its axes (edges and corners across the segment) and for a sphere.
TEST(Contact, LineForcesAreTheEnergysGradient) {
  const char* block = R"(
[[point]]
name = "a"
position = [-0.9, 0.1, 0.3]
mass = 1.0
[[point]]
name = "b"
position = [0.8, -0.2, 0.42]
mass = 1.0
[[cable]]
name = "c"
points = ["a", "b"]
diameter = 0.01
[[boulder]]
name = "block"
SHAPE
mass = 100.0
position = [0.0, 0.0, 0.0]
rotation = [10.0, 25.0, 5.0]
[contact]
friction = 0.0
)";
  for (const char* shape : {"shape = \"etag\"\nedge = 1.0", "shape = \"sphere\"\nradius = 0.5"}) {
    std::string text = block;
    text.replace(text.find("SHAPE"), 5, shape);
    const Model m = test::model_from(std::string("[solver]\ndt = 1e-5\ngravity = [0.0, 0.0, 0.0]\n") + text +
                                     "[[phase]]\nname = \"p\"\nduration = 0.001\n");
    State s = make_state(m);
    auto energy = [&](State& st) {
      for (auto& f : st.f) f.setZero();
      st.bf[0].setZero(), st.bt[0].setZero();
      contact::boulder_stage(m, st);
      return st.contact_elastic;
    };
    const double E0 = energy(s);
    ASSERT_GT(E0, 0);
    const std::vector<Vec3> f = {s.f[0], s.f[1]};
    const Vec3 fb = s.bf[0], tb = s.bt[0];
    const double h = 1e-7, scale = fb.norm();
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < 2; ++i) {
        State p = s, q = s;
        p.x[i][k] += h, q.x[i][k] -= h;
        EXPECT_NEAR(-(energy(p) - energy(q)) / (2 * h), f[i][k], 1e-5 * scale) << "node " << i << " axis " << k;
      }
      State p = s, q = s;
      p.bx[0][k] += h, q.bx[0][k] -= h;
      EXPECT_NEAR(-(energy(p) - energy(q)) / (2 * h), fb[k], 1e-5 * scale) << "body axis " << k;
      const Vec3 axis = Vec3::Unit(k);
      p = s, q = s;
      p.bq[0] = Quat(Eigen::AngleAxisd(h, axis)) * s.bq[0];
      q.bq[0] = Quat(Eigen::AngleAxisd(-h, axis)) * s.bq[0];
      EXPECT_NEAR(-(energy(p) - energy(q)) / (2 * h), tb[k], 1e-5 * scale) << "body turn " << k;
    }
    EXPECT_NEAR((f[0] + f[1] + fb).norm(), 0.0, 1e-9 * scale);  // equal and opposite
  }
}

TEST(Contact, SpherePressedOnASegmentAndOnALoneNode) {
  const double k = 2e6, kl = k / 0.1;  // [N/m], [N/m^2]: the line penalty's default
  const Model m = test::model_from(scene("stiffness = 2e6\nfriction = 0.0\n"));
  ASSERT_TRUE(m.has(kContact));
  EXPECT_DOUBLE_EQ(m.contact.line_stiffness, kl);
  State s = make_state(m);
  compute_forces(m, s, false);
  // 1 cm into the bar, centred at x = 0.5, three quarters along it: the bar's points at
  // distance rho = hypot(r0, u) from the centre press with k_l (R - rho) along the radius,
  // so the resultant is k_l r0 (2 R asinh(h / r0) - 2 h) (r0 = 0.49 m, h the half chord)
  // and, the load symmetric about x = 0.5, the nodes carry 1/4 and 3/4 of it, downwards.
  const double R = 0.5, r0 = 0.49, h = std::sqrt(R * R - r0 * r0);
  const double F = kl * r0 * (2 * R * std::asinh(h / r0) - 2 * h);
  EXPECT_NEAR(s.bf[0].z(), F, 1e-9 * F);
  EXPECT_NEAR(s.f[0].z(), -0.25 * F, 1e-9 * F);
  EXPECT_NEAR(s.f[1].z(), -0.75 * F, 1e-9 * F);
  EXPECT_NEAR((s.f[0] + s.f[1] + s.bf[0]).norm(), 0.0, 1e-9 * F);  // equal and opposite
  EXPECT_NEAR(s.bt[0].norm(), 0.0, 1e-9 * F);                      // through the centre
  EXPECT_EQ(s.n_contacts, 1);
  // The same sphere 2 cm onto the lone node: the point penalty k times the depth.
  s.bx[0] = Vec3(5.0, 0.0, 0.48);
  compute_forces(m, s, false);
  EXPECT_NEAR(s.f[2].z(), -k * 0.02, 1e-6 * k * 0.02);
  EXPECT_NEAR(s.bf[0].z(), k * 0.02, 1e-6 * k * 0.02);
}

// A block dropped face-down onto two parallel segments between fixed anchors, its face
// along them to round-off (no tilt, the case where the deepest point of a segment is any of
// its points): the line contact has an equilibrium there and the hold's relaxation reaches
// it; each segment's ends carry equal shares, and the four anchors the block's weight.
TEST(Contact, BlockRestingAlongTwoSegmentsReachesItsEquilibrium) {
  std::string t = R"(
[solver]
dt = 1e-5
gravity = [0.0, 0.0, -9.81]
[contact]
friction = 0.5
)";
  for (const char* y : {"-0.2", "0.2"}) {
    const std::string c = std::string("c") + (y[0] == '-' ? "n" : "p");
    t += test::anchored_cable_named(c, c + ".a", c + ".b", std::string("[-1.0, ") + y + ", 0.0]",
                                    std::string("[1.0, ") + y + ", 0.0]", 1, 0.012);
  }
  t += R"(
[[boulder]]
name = "block"
shape = "etag"
edge = 1.0
mass = 100.0
position = [0.0, 0.0, 5.0]
)";
  t += test::impact_phase("drop", "block", "[0.0, 0.0, 0.0]", "[0.0, 0.0, -1.0]", 0.01, 0.01, "gap = 0.001\n");
  t += R"(
[[phase]]
name = "hold"
type = "equilibrium"
duration = 3.0
kinetic_damping = true
residual_tol = 1e-3
)";
  const Model m = test::model_from(t);
  const RunResult r = run(m, RunOptions{});
  ASSERT_TRUE(r.completed) << r.message;
  const auto& hold = r.summary["phases"][1];
  std::printf("[contact] block along two segments: hold %.3f s, %lld steps, residual %.2e at %s\n",
              hold["t_end"].get<double>() - hold["t_start"].get<double>(),
              static_cast<long long>(hold["steps"].get<int64_t>()), hold["residual_rel"].get<double>(),
              hold["residual_at"].get<std::string>().c_str());
  EXPECT_LT(hold["residual_rel"].get<double>(), 1e-3);
  EXPECT_LT(hold["t_end"].get<double>() - hold["t_start"].get<double>(), 1.0);
  const double W = 100.0 * 9.81;  // [N]
  double cables = 0;              // [N] the cables' own weight, on their anchors
  for (int i = 0; i < m.nodes.size(); ++i) cables += m.nodes.mass[i] * 9.81;
  ASSERT_EQ(r.state.reaction.size(), 4u);
  Vec3 held = Vec3::Zero();
  for (const Vec3& f : r.state.reaction) held += f;
  EXPECT_NEAR(held.z(), W + cables, 2e-3 * W);
  for (const Vec3& f : r.state.reaction) EXPECT_NEAR(f.z(), (W + cables) / 4, 2e-3 * W);
  // The block sits level, on its face.
  const Vec3 up = r.state.bq[0].toRotationMatrix() * Vec3::UnitZ();
  EXPECT_GT(up.z(), 1 - 1e-6);
}

TEST(Contact, KeysAreChecked) {
  const std::string err = test::build_error(scene("stiffness = -1.0\n"));
  EXPECT_NE(err.find("contact.stiffness"), std::string::npos) << err;
  const std::string unknown = test::build_error(scene("stifness = 1e6\n"));
  EXPECT_NE(unknown.find("contact.stifness"), std::string::npos) << unknown;
}

}  // namespace
}  // namespace nf
