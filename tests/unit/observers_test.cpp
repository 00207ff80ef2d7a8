// The runner's observers (core/procedures/observers.*), each on a state set by hand: the
// sensor sampler's values and maxima, the energy watch's instability verdict and culprit,
// the impact and deflection trackers, the out-of-balance force, the loose nodes of a torn
// ring, and the launch's energy booked as external.
#include "procedures/observers.h"

#include <gtest/gtest.h>

#include "components/registry.h"
#include "step/energy.h"
#include "step/step.h"
#include "unit/kind_test_common.h"

namespace nf {
namespace {

// A 2 kg point on a 1 m cable under an anchor, a sphere far away, one ring hanging free.
const char* kScene = R"(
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
name = "A"

[[cable]]
name = "c"
points = ["top", "mass"]
diameter = 0.01

[[ring_net]]
name = "ring"
type = "R275"
rows = 1
rings_per_row = 1
origin = [5.0, 0.0, 0.0]

[[anchor]]
point = "ring[0,0]"

[[boulder]]
name = "ball"
shape = "sphere"
radius = 0.2
mass = 50.0
position = [0.0, 10.0, 0.0]

[[sensor]]
name = "T"
cable = "c"

[[sensor]]
name = "R"
anchor = "A"

[[phase]]
name = "launch"
type = "impact"
boulder = "ball"
position = [0.0, 10.0, 5.0]
velocity = [0.0, 0.0, -3.0]
stop_speed = 0.5
duration = 0.1

[[phase]]
name = "hold"
type = "equilibrium"
duration = 0.1
damping = 10.0
)";

struct Observers : ::testing::Test {
  Model m = test::model_from(kScene);
  State s = make_state(m);
  void SetUp() override {
    compute_forces(m, s, false);
    sample_energy(m, s);
  }
};

TEST_F(Observers, SensorSamplerKeepsValuesAndMaxima) {
  SensorSampler sensors(m);
  sensors.read(m, s);
  const double t0 = s.tension[0];
  EXPECT_EQ(sensors.value[0], t0);
  EXPECT_EQ(sensors.value[1], s.reaction[0].norm());
  s.tension[0] = 0.5 * t0;
  sensors.read(m, s);
  EXPECT_EQ(sensors.value[0], 0.5 * t0);
  EXPECT_EQ(sensors.max[0], t0);  // the largest since the reset
  sensors.reset_max();
  EXPECT_EQ(sensors.max[0], 0.0);
}

// Every cable's largest tension and every anchor's reaction, their peaks and when.
TEST_F(Observers, ElementPeaksOfEveryCableAndAnchor) {
  ElementPeaks peaks(m);
  ASSERT_EQ(peaks.name.size(), 3u);  // cable c, anchors A and the ring's
  EXPECT_EQ(peaks.name[0], "c");
  EXPECT_EQ(peaks.name[1], "A");
  EXPECT_EQ(component_kinds()[peaks.kind[0]].name, std::string("cable"));
  EXPECT_EQ(component_kinds()[peaks.kind[1]].name, std::string("anchor"));
  s.t = 0.25;
  const double t0 = 1200.0;  // [N]
  s.tension[0] = t0;
  s.reaction[0] = Vec3(3.0, 0.0, 4.0);
  peaks.read(m, s);
  EXPECT_EQ(peaks.now[1], 5.0);
  EXPECT_EQ(peaks.now[0], t0);
  EXPECT_EQ(peaks.now[1], s.reaction[0].norm());
  s.t = 0.5;
  s.tension[0] = 0.5 * t0;
  peaks.read(m, s);
  EXPECT_EQ(peaks.now[0], 0.5 * t0);
  EXPECT_EQ(peaks.peak[0], t0);  // the largest, at the time it was read
  EXPECT_EQ(peaks.t_peak[0], 0.25);
  peaks.reset();
  EXPECT_EQ(peaks.peak[0], 0.0);
}

TEST_F(Observers, EnergyWatchStopsOnGrowthAndNamesTheFastestNode) {
  EnergyWatch w;
  w.start(s);
  std::string msg;
  EXPECT_TRUE(w.check(m, s, msg));
  EXPECT_TRUE(msg.empty());
  const int n = test::node_named(m, "mass");
  s.v[n] = Vec3(0, 0, 100);  // 10 kJ from nowhere
  EXPECT_FALSE(w.check(m, s, msg));
  EXPECT_NE(msg.find("the energy grew without a source"), std::string::npos) << msg;
  EXPECT_NE(msg.find("fastest node 'mass' at 100 m/s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cable 'c'"), std::string::npos) << msg;  // its stiffest element
  s.v[n] = Vec3(0, 0, NAN);
  EXPECT_FALSE(w.check(m, s, msg));
  EXPECT_NE(msg.find("non-finite"), std::string::npos) << msg;
}

// A boulder that blows up is named, not the fastest of the slow nodes.
TEST_F(Observers, EnergyWatchNamesAFastBoulderNotASlowNode) {
  EnergyWatch w;
  w.start(s);
  std::string msg;
  s.v[test::node_named(m, "mass")] = Vec3(0, 0, 0.02);
  s.bv[0] = Vec3(0, 0, -3000);
  EXPECT_FALSE(w.check(m, s, msg));
  EXPECT_NE(msg.find("boulder '" + m.bodies.name[0] + "' at 3000 m/s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("the fastest: 'mass' at 0.02 m/s"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("fastest node"), std::string::npos) << msg;
}

TEST_F(Observers, ImpactTrackerFirstContactTravelAndBraking) {
  const Phase& p = m.phases[0];
  const Vec3 dir(0, 0, -1);
  ImpactTracker it;
  s.bx[0] = Vec3(0, 10, 1);
  s.bv[0] = Vec3(0, 0, -3);
  s.t = 0.01;
  EXPECT_FALSE(it.step(s, p, dir));
  EXPECT_LT(it.t_contact, 0);  // no contact yet
  s.n_contacts = 3;
  s.t = 0.02;
  EXPECT_FALSE(it.step(s, p, dir));
  EXPECT_EQ(it.t_contact, 0.02);
  s.bx[0] = Vec3(0, 10, 0.6);  // 0.4 m further along the impact
  s.bv[0] = Vec3(0, 0, 1.0);   // and rebounding: braked
  s.t = 0.05;
  EXPECT_FALSE(it.step(s, p, dir));
  EXPECT_NEAR(it.travel, 0.4, 1e-12);
  EXPECT_EQ(it.t_braked, 0.05);
  s.bv[0] = Vec3(0, 0, 0.1);  // slower than stop_speed: the impact may end
  EXPECT_TRUE(it.step(s, p, dir));
}

TEST_F(Observers, DeflectionTrackerFromThePretestAndThePhaseStart) {
  const Vec3 dir(0, 0, -1);
  LooseNodes loose;
  const std::vector<Vec3> pretest = s.x;
  std::vector<Vec3> start = s.x;
  const int n = test::node_named(m, "mass");
  start[n].z() -= 0.1;  // the phase started 0.1 m down
  DeflectionTracker d;
  s.x[n].z() -= 0.3;
  s.t = 0.5;
  d.frame(m, s, m.phases[0], pretest, start, dir, loose.get(m, s));
  EXPECT_NEAR(d.max, 0.3, 1e-12);
  EXPECT_NEAR(d.max_phase, 0.2, 1e-12);
  EXPECT_EQ(d.t_max, 0.5);
  s.x[n].z() += 0.1;  // back up: the maximum stays
  d.frame(m, s, m.phases[0], pretest, start, dir, loose.get(m, s));
  EXPECT_NEAR(d.max, 0.3, 1e-12);
}

TEST_F(Observers, OutOfBalanceTakesTheDampingForceBackOut) {
  const int n = test::node_named(m, "mass");
  for (Vec3& f : s.f) f.setZero();
  s.f[n] = Vec3(0, 0, -3.0);
  const double wscale = 50 * 9.81;
  Residual r = out_of_balance(m, s, wscale);
  EXPECT_NEAR(r.value, 3.0 / wscale, 1e-15);
  EXPECT_EQ(r.at, "node 'mass'");
  // A node moving against its damping force -c v is not out of balance by that force.
  s.damping = 10;
  s.v[n] = Vec3(0, 0, -0.15);
  s.f[n] = Vec3(0, 0, -3.0) - s.damping * m.nodes.mass[n] * s.v[n];  // its mass with its share of the cable
  r = out_of_balance(m, s, wscale);
  EXPECT_NEAR(r.value, 3.0 / wscale, 1e-12);
}

TEST_F(Observers, LooseNodesAreThoseOfTornRingsOnly) {
  LooseNodes loose;
  for (uint8_t l : loose.get(m, s)) EXPECT_EQ(l, 0);
  s.ring.broken[0] = 1;
  s.ring.n_broken = 1;
  const std::vector<uint8_t>& l = loose.get(m, s);
  int n_loose = 0;
  for (int i = 0; i < m.nodes.size(); ++i) n_loose += l[i];
  EXPECT_EQ(n_loose, 3);  // the torn ring's 4 nodes but its anchored one
  EXPECT_EQ(l[test::node_named(m, "ring[0,0]")], 0);
  EXPECT_EQ(l[test::node_named(m, "mass")], 0);
}

TEST_F(Observers, LaunchBooksItsEnergyAsExternal) {
  BoulderActions actions{m, s, false};
  const double before = s.energy.external;
  actions.begin_phase(m.phases[0]);
  EXPECT_EQ(s.active[0], 1);
  EXPECT_EQ(s.bv[0], Vec3(0, 0, -3));
  // Kinetic 0.5 m v^2 and the potential of moving the ball from z = 0 to 5 m.
  const double e = 0.5 * 50 * 9 + 50 * 9.81 * 5.0;
  EXPECT_NEAR(s.energy.external - before, e, 1e-9 * e);
}

}  // namespace
}  // namespace nf
