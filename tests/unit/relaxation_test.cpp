// The relaxation (core/procedures/relaxation.*): active only for an equilibrium with
// kinetic damping and a step ratio, on its own step never below the scene's dt; kinetic
// damping zeroes every velocity at a peak of the kinetic energy and books it as damping,
// and damps the velocities by a factor fading out after each peak;
// a boulder moving against its force is quenched on its own; free nodes with headroom
// move on fictitious inertia (their weight their own) and get their masses back at the end;
// a node whose bound rises gets inertia so that the step does not fall.
#include "procedures/relaxation.h"

#include <gtest/gtest.h>

#include "model/stable_dt.h"
#include "procedures/observers.h"

#include "step/energy.h"
#include "step/step.h"
#include "unit/kind_test_common.h"

namespace nf {
namespace {

std::string scene(const std::string& phase_keys) {
  return R"(
[solver]
dt = 1e-5
gravity = [0.0, 0.0, -9.81]

[[point]]
name = "top"
position = [0.0, 0.0, 1.0]

[[point]]
name = "mass"
position = [0.0, 0.0, 0.0]
mass = 2.0

[[anchor]]
point = "top"

[[cable]]
name = "c"
points = ["top", "mass"]
diameter = 0.01

[[boulder]]
name = "ball"
shape = "sphere"
radius = 0.2
mass = 50.0
position = [3.0, 0.0, 0.0]

[[phase]]
name = "settle"
type = "equilibrium"
duration = 0.1
)" + phase_keys;
}

TEST(Relaxation, ActiveOnlyWithKineticDampingAndAStepRatio) {
  const Model plain = test::model_from(scene("damping = 5.0\n"));
  State s = make_state(plain);
  const Relaxation off(plain, s, plain.phases[0]);
  EXPECT_FALSE(off.active());
  EXPECT_EQ(off.step(), plain.dt);
  const Model relax = test::model_from(scene("kinetic_damping = true\nstep_ratio = 0.8\n"));
  State r = make_state(relax);
  const Relaxation on(relax, r, relax.phases[0]);
  EXPECT_TRUE(on.active());
  EXPECT_GE(on.step(), relax.dt);                        // never below the scene's dt
  EXPECT_LE(on.step(), 0.8 * relax.dt_critical * 1.01);  // at most its share of the critical step
}

TEST(Relaxation, KineticPeaksAreQuenchedAndBookedAsDamping) {
  const Model m = test::model_from(scene("kinetic_damping = true\nstep_ratio = 0.0\n"));
  State s = make_state(m);
  Relaxation relax(m, s, m.phases[0]);
  const int n = test::node_named(m, "mass");
  const double mass = m.nodes.mass[n];
  s.v[n] = Vec3(0, 0, -1);       // 1 J
  relax.quench_kinetic_peaks();  // rising from 0: kept, damped by a quarter (the phase's start)
  EXPECT_DOUBLE_EQ(s.v[n].z(), -0.75);
  EXPECT_NEAR(s.energy.damping, 0.5 * mass * (1 - 0.75 * 0.75), 1e-12);
  s.v[n] = Vec3(0, 0, -0.5);  // falling: the peak has passed, every velocity is zeroed
  double before = s.energy.damping;
  relax.quench_kinetic_peaks();
  EXPECT_EQ(s.v[n].norm(), 0.0);
  EXPECT_NEAR(s.energy.damping - before, 0.5 * mass * 0.25, 1e-12);  // its kinetic energy then
  // Rising again: damped by a quarter for 6 steps after the peak, then by 0.99 less each
  // step, and no longer once the factor is below 1e-3.
  double factor = 0.25;
  for (int k = 1; k <= 700; ++k) {
    const double v0 = -1e-3 * k;  // [m/s] rising kinetic energy
    s.v[n] = Vec3(0, 0, v0);
    before = s.energy.damping;
    relax.quench_kinetic_peaks();
    ASSERT_DOUBLE_EQ(s.v[n].z(), (1 - factor) * v0) << "step " << k;
    ASSERT_NEAR(s.energy.damping - before, 0.5 * mass * v0 * v0 * (1 - (1 - factor) * (1 - factor)), 1e-15);
    if (k > 5) factor *= 0.99;
    if (factor < 1e-3) factor = 0;
  }
  EXPECT_EQ(factor, 0.0);
  // A boulder moving against its force is stopped on its own and its energy booked.
  s.active[0] = 1;
  s.bv[0] = Vec3(0, 0, 2);
  s.bf[0] = Vec3(0, 0, -490.5);
  const double b0 = s.energy.damping;
  relax.quench_kinetic_peaks();
  EXPECT_EQ(s.bv[0].norm(), 0.0);
  EXPECT_NEAR(s.energy.damping - b0, 0.5 * 50 * 4, 1e-9);
}

// A stiff cable holding a 2 kg node, a soft one below it holding a 50 kg node: the heavy
// node's bound is far below the stiff one's, so it relaxes on fictitious inertia at half
// the largest bound. The equilibrium is the static one (each cable stretched by the
// weight below it), the real masses come back at the end, and the ledger closes to the
// integrator's order: its error falls as the square of the step.
struct Relaxed {
  int steps = 0;
  double ledger_error = 0, damping = 0;  // [J]
};

// The scene with a 50 kg node on a soft cable below the 2 kg one.
Model two_cables(const std::string& phase_keys) {
  return test::model_from(scene(phase_keys) + R"(
[[point]]
name = "heavy"
position = [0.0, 0.0, -1.0]
mass = 50.0

[[cable]]
name = "soft"
points = ["mass", "heavy"]
diameter = 0.002
)");
}

Relaxed relax_two_cables(double step_ratio) {
  const Model m =
      two_cables("kinetic_damping = true\nstep_ratio = " + std::to_string(step_ratio) + "\nresidual_tol = 1e-9\n");
  State s = make_state(m);
  const int a = test::node_named(m, "mass"), b = test::node_named(m, "heavy");
  s.active[0] = 0;  // the boulder waits for a launch, as in a run
  compute_forces(m, s);
  sample_energy(m, s);
  const double e0 = s.energy.total();
  Relaxation relax(m, s, m.phases[0]);
  EXPECT_EQ(s.node_inertia.size(), static_cast<size_t>(m.nodes.size()));
  // The largest bound keeps its mass, and a little more for its lighter neighbour's cross
  // term (keep_step).
  EXPECT_GE(s.node_inertia[a], m.nodes.mass[a]);
  EXPECT_LT(s.node_inertia[a], 1.1 * m.nodes.mass[a]);
  EXPECT_LT(s.node_inertia[b], 0.1 * m.nodes.mass[b]);
  EXPECT_EQ(s.inv_mass[b], 1 / s.node_inertia[b]);
  compute_forces(m, s);
  EXPECT_EQ(s.f[b], m.nodes.mass[b] * m.gravity);  // its weight stays its own
  s.dt = relax.step();
  EXPECT_LE(s.dt, std::max(m.dt, step_ratio * critical_step(m, s) * (1 + 1e-12)));  // the lighter state's step
  const double wscale = m.nodes.mass[a] * m.gravity.norm();
  Relaxed r;
  for (; r.steps < 100000 && out_of_balance(m, s, wscale).value > 1e-9; ++r.steps) {
    step(m, s);
    relax.quench_kinetic_peaks();
  }
  EXPECT_LT(r.steps, 100000);
  relax.end();
  EXPECT_TRUE(s.node_inertia.empty());
  EXPECT_EQ(s.inv_mass[b], 1.0 / m.nodes.mass[b]);
  EXPECT_EQ(s.v[b].norm(), 0.0);
  // The static answer: each cable stretched by the weight below it (EA (L - L0) / L0, L0 1 m).
  const double g = m.gravity.norm();
  const double za = -(m.nodes.mass[a] + m.nodes.mass[b]) * g / m.bars.ea[0];
  const double zb = -1 + za - m.nodes.mass[b] * g / m.bars.ea[1];
  EXPECT_NEAR(s.x[a].z(), za, 1e-6 * std::abs(za));
  EXPECT_NEAR(s.x[b].z(), zb, 1e-6 * std::abs(zb + 1 - za));
  sample_energy(m, s);
  r.ledger_error = s.energy.total() - e0;
  r.damping = s.energy.damping;
  return r;
}

TEST(Relaxation, FreeNodesWithHeadroomRelaxOnFictitiousInertia) {
  const Relaxed coarse = relax_two_cables(0.8), fine = relax_two_cables(0.1);
  std::printf("step ratio 0.8: %d steps, ledger %.2e of the damping; 0.1: %d steps, %.2e\n", coarse.steps,
              coarse.ledger_error / coarse.damping, fine.steps, fine.ledger_error / fine.damping);
  EXPECT_LT(std::abs(fine.ledger_error), 2e-3 * fine.damping);
  const double order = std::log(coarse.ledger_error / fine.ledger_error) / std::log(8.0);
  EXPECT_NEAR(order, 2.0, 0.2);  // the integrator's, not a booking error (which would not fall)
}

// A node whose bound rose during the phase (here the stiff cable's node, on a quarter of its
// inertia as if its stiffness had quadrupled) would take the step down: keep_step gives it
// the inertia back, its momentum kept and the kinetic energy that goes booked, until the
// step is the phase's again.
TEST(Relaxation, ANodeWhoseBoundRoseGetsInertiaAndTheStepStays) {
  const Model m = two_cables("kinetic_damping = true\nstep_ratio = 0.8\n");
  State s = make_state(m);
  s.active[0] = 0;
  Relaxation relax(m, s, m.phases[0]);
  const int a = test::node_named(m, "mass");
  const double step0 = relax.step(), inertia0 = s.node_inertia[a];
  s.node_inertia[a] /= 4;
  s.inv_mass[a] = 1 / s.node_inertia[a];
  EXPECT_LT(relax.step(), 0.6 * step0);
  s.v[a] = Vec3(0.1, 0, -0.3);
  const Vec3 p0 = s.node_inertia[a] * s.v[a];                         // [kg m/s]
  const double ke0 = 0.5 * s.node_inertia[a] * s.v[a].squaredNorm();  // [J]
  const double d0 = s.energy.damping;
  relax.keep_step();
  EXPECT_GT(s.node_inertia[a], 2 * inertia0 / 4);
  EXPECT_EQ(s.inv_mass[a], 1 / s.node_inertia[a]);
  EXPECT_LT((s.node_inertia[a] * s.v[a] - p0).norm(), 1e-14 * p0.norm());  // momentum kept
  const double ke1 = 0.5 * s.node_inertia[a] * s.v[a].squaredNorm();
  EXPECT_GT(ke0 - ke1, 0.1 * ke0);
  EXPECT_NEAR(s.energy.damping - d0, ke0 - ke1, 1e-14 * ke0);  // what goes is booked
  for (int k = 0; k < 50 && relax.step() < step0 * (1 - 1e-9); ++k) relax.keep_step();
  EXPECT_GE(relax.step(), step0 * (1 - 1e-9));
  EXPECT_LE(s.node_inertia[a], 1.01 * inertia0);  // its bound back, not more
}

}  // namespace
}  // namespace nf
