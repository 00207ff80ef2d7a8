// Free fall of a point mass and of a sphere (3 m apart: they never touch) for 1 s, against
// z(t) = z0 - g t^2 / 2, v(t) = v0 - g t. Velocity Verlet integrates a constant
// acceleration exactly, so only round-off separates the run from the closed form.
#include "validation/scene_fixture.h"

namespace nf::validation {
namespace {

constexpr const char* kScene = R"(
[solver]
dt = 1e-4
gravity = [0.0, 0.0, -9.81]

[[point]]
name = "mass"
position = [0.0, 0.0, 10.0]
mass = 2.0

[[boulder]]
name = "ball"
shape = "sphere"
radius = 0.2
mass = 100.0
position = [3.0, 0.0, 10.0]
velocity = [1.0, 0.0, 0.0]

[[phase]]
name = "fall"
duration = 1.0
)";

// Round-off only: 1e4 steps, each adding O(1e-16) relative error to O(10) m quantities,
// gives ~1e-12; 1e-9 relative is the brief's bound and still 1000x above that.
constexpr double kTolRel = 1e-9;

TEST(FreeFall, PointAndSphereFollowTheParabola) {
  Stopwatch sw;
  const Model m = model_from(kScene, "free_fall.toml");
  const RunResult r = run_in_process(m);
  ASSERT_TRUE(r.completed) << r.message;
  const State& s = r.state;
  const double t = 1.0, g = 9.81, z0 = 10.0;

  EXPECT_EQ(s.step, 10000);
  EXPECT_DOUBLE_EQ(s.t, t);

  // Point mass.
  const double z_exact = z0 - 0.5 * g * t * t;  // 5.095 m
  const double vz_exact = -g * t;
  report("point z(1 s) [m]", s.x[0].z(), z_exact, kTolRel);
  report("point vz(1 s) [m/s]", s.v[0].z(), vz_exact, kTolRel);
  EXPECT_NEAR(s.x[0].z(), z_exact, kTolRel * std::abs(z_exact));
  EXPECT_NEAR(s.v[0].z(), vz_exact, kTolRel * std::abs(vz_exact));
  EXPECT_EQ(s.x[0].x(), 0.0);
  EXPECT_EQ(s.x[0].y(), 0.0);
  EXPECT_EQ(s.v[0].x(), 0.0);

  // Sphere: same parabola plus uniform horizontal motion at 1 m/s.
  ASSERT_EQ(s.bx.size(), 1u);
  report("sphere z(1 s) [m]", s.bx[0].z(), z_exact, kTolRel);
  report("sphere vz(1 s) [m/s]", s.bv[0].z(), vz_exact, kTolRel);
  report("sphere x(1 s) [m]", s.bx[0].x(), 3.0 + 1.0 * t, kTolRel);
  EXPECT_NEAR(s.bx[0].z(), z_exact, kTolRel * std::abs(z_exact));
  EXPECT_NEAR(s.bv[0].z(), vz_exact, kTolRel * std::abs(vz_exact));
  EXPECT_NEAR(s.bx[0].x(), 4.0, kTolRel * 4.0);
  EXPECT_NEAR(s.bv[0].x(), 1.0, kTolRel);
  EXPECT_EQ(s.bw[0].norm(), 0.0);  // no torque: no spin

  // They stayed apart: no contact ever (the point is a lone contact node).
  EXPECT_EQ(s.n_contacts, 0);
  EXPECT_EQ(s.energy.contact_damping, 0.0);
  EXPECT_EQ(s.energy.friction, 0.0);

  // Energy: kinetic + gravitational is exactly conserved by the exact trajectory.
  const double err = r.summary["energy"]["balance_error_rel"].get<double>();
  std::printf("[validation] energy balance_error_rel %.3e (tol %.1e)\n", err, kTolRel);
  EXPECT_LT(err, kTolRel);
  // The ledger itself: gravitational energy released = (m_point + m_sphere) g h.
  const double drop = 0.5 * g * t * t;
  const double ke = 0.5 * 2.0 * vz_exact * vz_exact + 0.5 * 100.0 * (vz_exact * vz_exact + 1.0);
  report("kinetic energy (1 s) [J]", s.energy.kinetic, ke, kTolRel);
  EXPECT_NEAR(s.energy.kinetic, ke, kTolRel * ke);
  EXPECT_NEAR(s.energy.gravitational, 102.0 * g * (z0 - drop), kTolRel * 102.0 * g * z0);
  std::printf("[validation] free fall run time %.3f s\n", sw.seconds());
}

// The same fall stepped by hand: the closed form holds at every step, not only at the end.
TEST(FreeFall, EveryStepMatchesClosedForm) {
  const Model m = model_from(kScene, "free_fall.toml");
  State s = make_state(m);
  compute_forces(m, s);
  double worst = 0;
  for (int k = 1; k <= 10000; ++k) {
    step(m, s);
    const double t = s.t;
    const double z = 10.0 - 0.5 * 9.81 * t * t;
    worst = std::max(worst, std::abs(s.x[0].z() - z) / z);
    worst = std::max(worst, std::abs(s.bx[0].z() - z) / z);
    worst = std::max(worst, std::abs(s.v[0].z() + 9.81 * t) / std::max(9.81 * t, 1e-3));
  }
  std::printf("[validation] free fall worst per-step rel. error %.3e (tol %.1e)\n", worst, kTolRel);
  EXPECT_LT(worst, kTolRel);
}

}  // namespace
}  // namespace nf::validation
