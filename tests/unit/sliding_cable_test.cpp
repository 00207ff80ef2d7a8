// Sliding cable (capstan law) against closed forms: the capstan Atwood machine, the
// frictionless mass settling on the ellipse, length conservation, mu = 0, pinned points,
// large slips, and the curtain switch.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "components/sliding_cable.h"
#include "model/builder.h"
#include "procedures/runner.h"
#include "scene_snippets.h"
#include "scene/reader.h"
#include "step/energy.h"
#include "model/stable_dt.h"
#include "step/step.h"

namespace {

constexpr double kG = 9.81;

nf::Model build(const std::string& text) { return nf::build_model(nf::SceneDoc::parse(text, "test.toml")); }

std::string vec(double x, double y, double z) {
  return "[" + std::to_string(x) + ", " + std::to_string(y) + ", " + std::to_string(z) + "]";
}

// Two masses hanging from a cable over fixed corner points. Corners: the list of route
// points between A (heavy) and B; both strands hang vertically.
struct Atwood {
  double m1, m2, mu;
  std::vector<std::array<double, 3>> corners;
  std::string extra;
  std::string scene() const {
    std::string s = "[solver]\ndt = 1e-5\n";
    const auto& c0 = corners.front();
    const auto& c1 = corners.back();
    s += "[[point]]\nname = \"A\"\nposition = " + vec(c0[0], c0[1], -1.0) + "\nmass = " + std::to_string(m1) + "\n";
    s += "[[point]]\nname = \"B\"\nposition = " + vec(c1[0], c1[1], -1.0) + "\nmass = " + std::to_string(m2) + "\n";
    std::string route = "\"A\"";
    for (size_t i = 0; i < corners.size(); ++i) {
      const std::string n = "C" + std::to_string(i);
      s += nf::test::anchored_point(n, vec(corners[i][0], corners[i][1], corners[i][2]));
      route += ", \"" + n + "\"";
    }
    route += ", \"B\"";
    s += "[[sliding_cable]]\nname = \"rope\"\npoints = [" + route +
         "]\ndiameter = 0.006\n"
         "linear_density = 0.0\nfriction = " +
         std::to_string(mu) + "\n" + extra;
    s += "[[phase]]\nname = \"run\"\nduration = 1.0\n";
    return s;
  }
};

// Total wrap angle [rad] of the cable over its interior points, from the Model geometry.
double total_wrap(const nf::Model& m) {
  const auto& sc = m.sliding;
  double th = 0;
  for (int k = 1; k < sc.count[0]; ++k) {
    const nf::Vec3 a = (m.nodes.x0[sc.n1[k - 1]] - m.nodes.x0[sc.n0[k - 1]]).normalized();
    const nf::Vec3 b = (m.nodes.x0[sc.n1[k]] - m.nodes.x0[sc.n0[k]]).normalized();
    th += std::acos(std::clamp(a.dot(b), -1.0, 1.0));
  }
  return th;
}

struct AtwoodResult {
  double accel;                         // [m/s^2] of the heavy mass, downwards (fit)
  double ratio;                         // time-averaged T_A / T_B
  double max_disp;                      // [m] largest downward displacement of A
  double slipped;                       // [m] material moved through the first corner after 0.1 s
  double drift;                         // [m] largest movement of A after 0.1 s
  double length_drift;                  // relative change of the total unstretched length
  double balance;                       // energy balance error, relative
  int64_t solves = 0, unconverged = 0;  // solves that moved material; those left off the law
};

AtwoodResult run_atwood(const Atwood& a, double duration) {
  const nf::Model m = build(a.scene());
  nf::State s = nf::make_state(m);
  nf::compute_forces(m, s);
  nf::sample_energy(m, s);
  const double e0 = s.energy.total();
  double total0 = 0;
  for (double l : s.slide.rest) total0 += l;
  const int steps = static_cast<int>(duration / m.dt);
  const int nA = m.sliding.n0[0];
  const int last = m.sliding.count[0] - 1;
  const double z0 = s.x[nA].z();
  // Least squares z(t) = c0 + c1 t + c2 t^2 after a settling time (the elastic transient).
  double S[5] = {0, 0, 0, 0, 0}, R[3] = {0, 0, 0};
  double ta = 0, tb = 0, max_disp = 0, emax = 0, scale = 0, slipped_01 = -1, z01 = 0, drift = 0;
  for (int i = 1; i <= steps; ++i) {
    nf::step(m, s);
    const double t = s.t, z = s.x[nA].z();
    max_disp = std::max(max_disp, z0 - z);
    if (slipped_01 < 0 && t >= 0.1) slipped_01 = s.slide.slipped[1], z01 = z;
    if (slipped_01 >= 0) drift = std::max(drift, std::abs(z - z01));
    if (t > 0.05) {
      double p = 1;
      for (int k = 0; k < 5; ++k) S[k] += p, p *= t;
      R[0] += z, R[1] += z * t, R[2] += z * t * t;
      ta += s.slide.tension[0];
      tb += s.slide.tension[last];
    }
    if (i % 100 == 0) {
      nf::sample_energy(m, s);
      emax = std::max(emax, std::abs(s.energy.total() - e0));
      scale = std::max(scale, s.energy.kinetic + s.energy.elastic + s.energy.dissipated());
    }
  }
  Eigen::Matrix3d A;
  A << S[0], S[1], S[2], S[1], S[2], S[3], S[2], S[3], S[4];
  const Eigen::Vector3d c = A.ldlt().solve(Eigen::Vector3d(R[0], R[1], R[2]));
  double total = 0;
  for (double l : s.slide.rest) total += l;
  return {-2 * c[2],
          tb > 0 ? ta / tb : 0,
          max_disp,
          s.slide.slipped[1] - slipped_01,
          drift,
          std::abs(total - total0) / total0,
          scale > 0 ? emax / scale : 0,
          s.slide.solves,
          s.slide.unconverged};
}

const std::vector<std::array<double, 3>> kTwoCorners = {{-0.05, 0, 0}, {0.05, 0, 0}};  // wrap pi
// One and a half turns around a square (wrap close to 3 pi), spiralling in y.
const std::vector<std::array<double, 3>> kSpiral = {{-0.05, 0, 0.05},     {0.05, 0.01, 0.05},  {0.05, 0.02, -0.05},
                                                    {-0.05, 0.03, -0.05}, {-0.05, 0.04, 0.05}, {0.05, 0.05, 0.05}};

TEST(SlidingCable, CapstanAtwoodAccelerationAndTensionRatio) {
  for (const auto& corners : {kTwoCorners, kSpiral})
    for (double mu : {0.0, 0.05, 0.1, 0.2}) {
      Atwood a{10, 4, mu, corners, ""};
      const nf::Model m = build(a.scene());
      const double E = std::exp(mu * total_wrap(m));
      if (a.m1 <= a.m2 * E) continue;  // sticks: covered below
      const AtwoodResult r = run_atwood(a, 0.6);
      const double expect = kG * (a.m1 - a.m2 * E) / (a.m1 + a.m2 * E);
      SCOPED_TRACE("mu = " + std::to_string(mu) + ", wrap = " + std::to_string(total_wrap(m)));
      std::printf(
          "[sliding] mu %.2f wrap %.4f rad: a = %.5f vs %.5f m/s^2 (%.2e), T ratio %.5f vs %.5f (%.2e), "
          "balance %.2e\n",
          mu, total_wrap(m), r.accel, expect, r.accel / expect - 1, r.ratio, E, r.ratio / E - 1, r.balance);
      EXPECT_NEAR(r.accel, expect, 0.01 * expect);  // 1 %: the issue's tolerance
      EXPECT_NEAR(r.ratio, E, 0.01 * E);
      EXPECT_LT(r.balance, 5e-3);  // friction work enters the ledger
      // Every solve that moved material ended on the capstan law (the run's own check).
      EXPECT_GT(r.solves, 0);
      EXPECT_EQ(r.unconverged, 0);
    }
}

TEST(SlidingCable, AtwoodSticksWithinTheFrictionRatio) {
  // m1/m2 = 1.5 < e^{0.3 pi} = 2.57: the masses hold. The cable starts at the mean of the
  // two weights (from slack, the undamped loading vibration would take both tensions
  // through zero, where any imbalance slips).
  const AtwoodResult r = run_atwood({6, 4, 0.3, kTwoCorners, "pretension = 49.0\n"}, 0.5);
  EXPECT_LT(r.max_disp, 1e-3);  // [m] loading transient of the stiff cable
  EXPECT_LT(r.drift, 1e-4);     // [m] vibration about the loaded position only
  EXPECT_EQ(r.slipped, 0.0);    // [m] nothing crosses the corners any more
  // Just above the ratio it slides.
  const double E = std::exp(0.3 * std::numbers::pi);
  const AtwoodResult r2 = run_atwood({4 * E * 1.2, 4, 0.3, kTwoCorners, ""}, 0.5);
  EXPECT_GT(r2.max_disp, 0.05);
}

TEST(SlidingCable, FrictionlessGivesOneTension) {
  Atwood a{10, 4, 0.0, kSpiral, ""};
  const nf::Model m = build(a.scene());
  nf::State s = nf::make_state(m);
  nf::compute_forces(m, s);
  for (int i = 0; i < 20000; ++i) {
    nf::step(m, s);
    const double t0 = s.slide.tension[0];
    for (double t : s.slide.tension) ASSERT_NEAR(t, t0, 1e-6 * std::max(1.0, t0)) << "step " << i;
  }
}

TEST(SlidingCable, LengthConservedOver100000Steps) {
  const AtwoodResult r = run_atwood({10, 4, 0.1, kSpiral, ""}, 1.0);  // 100,000 steps
  EXPECT_LT(r.length_drift, 1e-13);                                   // round-off only
}

TEST(SlidingCable, PinnedPointLetsNothingThrough) {
  const AtwoodResult r = run_atwood({10, 4, 0.0, kTwoCorners, "pinned = [\"C0\"]\n"}, 0.3);
  EXPECT_EQ(r.slipped, 0.0);
  EXPECT_LT(r.max_disp, 1e-3);  // the heavy side hangs on its own strand
}

// A frictionless mass on a cable between two anchors at different heights, in tilted
// gravity, settles where the two tensions are equal and their sum balances the weight:
// the point of the ellipse with foci at the anchors whose normal is the gravity direction.
TEST(SlidingCable, FrictionlessMassSettlesOnTheEllipse) {
  const std::string text = R"(
[solver]
dt = 1e-5
gravity = [2.0, 0.0, -9.6]
[[point]]
name = "A"
position = [0.0, 0.0, 0.0]
[[point]]
name = "B"
position = [4.0, 0.0, 1.0]
[[point]]
name = "M"
position = [1.0, 0.0, -1.5]
mass = 20.0
[[anchor]]
point = "A"
[[anchor]]
point = "B"
[[sliding_cable]]
name = "rope"
points = ["A", "M", "B"]
diameter = 0.008
linear_density = 0.0
friction = 0.0
[[phase]]
name = "settle"
type = "equilibrium"
duration = 60.0
damping = 4.0
residual_tol = 1e-9
)";
  const nf::Model m = build(text);
  nf::RunOptions o;
  const nf::RunResult r = nf::run(m, o);
  const nf::State& s = r.state;
  const int M = 2;
  const nf::Vec3 A = m.nodes.x0[0], B = m.nodes.x0[1], X = s.x[M];
  const double t0 = s.slide.tension[0], t1 = s.slide.tension[1];
  EXPECT_NEAR(t0, t1, 1e-8 * t0);
  // On the ellipse: |XA| + |XB| equals the stretched cable length.
  const double ea = m.sliding.ea[0];
  const double stretched = (s.slide.rest[0] + s.slide.rest[1]) * (1 + t0 / ea);
  EXPECT_NEAR((X - A).norm() + (X - B).norm(), stretched, 1e-9 * stretched);
  // The bisector of the two cable directions is along gravity: the ellipse's normal.
  const nf::Vec3 bis = ((A - X).normalized() + (B - X).normalized()).normalized();
  EXPECT_GT(bis.dot(-m.gravity.normalized()), 1 - 1e-9);
  // And the tension balances the weight.
  EXPECT_NEAR(t0 * ((A - X).normalized() + (B - X).normalized()).norm(), 20.0 * m.gravity.norm(), 1e-6 * 200);
}

// A fast mass running along a frictionless cable towards an anchor: the short segment
// stops at its minimum length instead of emptying, and nothing breaks.
TEST(SlidingCable, LargeSlipStopsAtTheMinimumSegment) {
  const std::string text = R"(
[solver]
dt = 1e-5
gravity = [0.0, 0.0, 0.0]
[[point]]
name = "A"
position = [0.0, 0.0, 0.0]
[[point]]
name = "B"
position = [4.0, 0.0, 0.0]
[[point]]
name = "M"
position = [2.0, 0.0, -0.2]
mass = 5.0
[[anchor]]
point = "A"
[[anchor]]
point = "B"
[[boulder]]
name = "far"
radius = 0.1
mass = 1.0
position = [100.0, 100.0, 100.0]
[[sliding_cable]]
name = "rope"
points = ["A", "M", "B"]
diameter = 0.008
linear_density = 0.0
friction = 0.0
pretension = 1000.0
[[phase]]
name = "run"
duration = 0.5
)";
  nf::Model m = build(text);
  nf::State s = nf::make_state(m);
  s.v[2] = nf::Vec3(-30, 0, 0);  // [m/s] along the cable, towards A
  nf::compute_forces(m, s);
  double lmin = 1e9;
  for (int i = 0; i < 50000; ++i) {
    nf::step(m, s);
    ASSERT_TRUE(s.x[2].allFinite()) << "step " << i;
    lmin = std::min(lmin, s.slide.rest[0]);
  }
  EXPECT_GE(lmin, m.sliding.rest_min[0] * (1 - 1e-12));
  EXPECT_NEAR(s.slide.rest[0] + s.slide.rest[1], m.sliding.rest0[0] + m.sliding.rest0[1], 1e-12);
}

// The step's bound on shortening: near the critical step, segments may drain only so far
// that with every sliding segment at its new minimum the estimate still admits dt (the
// construction's promise); far below it, min_segment_ratio alone governs.
TEST(SlidingCable, ShorteningIsLimitedToWhatTheTimeStepAllows) {
  const std::string scene = std::string(NETFALL_SOURCE_DIR) + "/templates/scenes/barrier_small.toml";
  const nf::Model ref = nf::load_model(scene, {"solver.dt=1e-7"});
  EXPECT_EQ(ref.sliding.step_limited, 0);                // 1/380 of the estimate: min_segment_ratio governs
  const nf::Model scene_dt = nf::load_model(scene, {});  // 1e-5 s: a few of the shortest
  char set[64];
  std::snprintf(set, sizeof set, "solver.dt=%.17g", 0.9 * ref.dt_critical);
  const nf::Model m = nf::load_model(scene, {set});
  EXPECT_GT(m.sliding.step_limited, scene_dt.sliding.step_limited);
  nf::Model worst = m;
  int raised = 0;
  for (int k = 0; k < m.sliding.segments(); ++k) {
    EXPECT_GE(m.sliding.rest_min[k], ref.sliding.rest_min[k]);  // only ever raised
    raised += m.sliding.rest_min[k] > ref.sliding.rest_min[k];
    worst.sliding.rest0[k] = m.sliding.rest_min[k];  // every segment drained to its minimum
  }
  EXPECT_EQ(raised, m.sliding.step_limited);
  EXPECT_GE(nf::estimate_stable_step(worst).dt_critical, m.dt * (1 - 1e-9));
  // With the old minimum, the same drained state would not be stable at this step.
  nf::Model old = m;
  for (int k = 0; k < m.sliding.segments(); ++k) old.sliding.rest0[k] = ref.sliding.rest_min[k];
  EXPECT_LT(nf::estimate_stable_step(old).dt_critical, m.dt);
}

// A run passes through a segment at its minimum length: its two points act as one contact
// (a node pressed against a post), the capstan law holding across both with the cable's
// turn between the outer segments, T_0 = e^{mu theta_03} T_2, while the short segment keeps
// the tension its minimum length gives. The short segment zig-zags (its two turns, 31 and
// 3 degrees, in opposite senses), so the old rule, the product of its points' own factors,
// would give a higher ratio. One static solve at fixed positions: segment 0 pulled taut,
// segment 1 (P1 - P2) at its minimum, segment 2 nearly slack or, in the second case,
// tauter than the short segment (both outer segments pull on it: the pair used to hold).
TEST(SlidingCable, RunPassesThroughASegmentAtItsMinimum) {
  using nf::test::anchored_point;
  const std::string text = "[solver]\ndt = 1e-5\ngravity = [0.0, 0.0, 0.0]\n" + anchored_point("A", "[0.0, 0.0, 0.0]") +
                           anchored_point("P1", "[1.0, 0.0, 0.3]") + anchored_point("P2", "[1.2, 0.0, 0.25]") +
                           anchored_point("B", "[2.5, 0.0, 0.0]") + R"(
[[sliding_cable]]
name = "rope"
points = ["A", "P1", "P2", "B"]
diameter = 0.008
linear_density = 0.0
friction = 0.2
min_segment_ratio = 0.9999
[[phase]]
name = "run"
duration = 0.1
)";
  nf::Model m = build(text);
  // Only segment 1 is that short a minimum (min_segment_ratio is per cable).
  m.sliding.rest_min[0] = 0.05 * m.sliding.rest0[0];
  m.sliding.rest_min[2] = 0.05 * m.sliding.rest0[2];
  for (const double t2 : {10.0, 3000.0}) {  // [N] segment 2's tension before the solve
    nf::State s = nf::make_state(m);
    const double ea = m.sliding.ea[0];
    std::vector<double> L(3);
    for (int k = 0; k < 3; ++k) L[k] = (s.x[m.sliding.n1[k]] - s.x[m.sliding.n0[k]]).norm();
    s.slide.rest[0] = ea * L[0] / (ea + 5000.0);  // 5 kN
    s.slide.rest[1] = m.sliding.rest_min[1];
    s.slide.rest[2] = ea * L[2] / (ea + t2);
    const double total = s.slide.rest[0] + s.slide.rest[1] + s.slide.rest[2];
    nf::sliding_cable::solve(m, s, 0);
    auto dir = [&](int k) { return (s.x[m.sliding.n1[k]] - s.x[m.sliding.n0[k]]).normalized(); };
    const double e1 = std::exp(0.2 * std::acos(dir(0).dot(dir(1))));
    const double e2 = std::exp(0.2 * std::acos(dir(1).dot(dir(2))));
    const double e02 = std::exp(0.2 * std::acos(dir(0).dot(dir(2))));  // the turn across the pair
    const double* T = s.slide.tension.data();
    std::printf(
        "[sliding] through the short segment (T2 %.0f N before): T = %.2f, %.2f, %.2f N; T0 / T2 = %.6f, "
        "e^(mu theta_02) = %.6f, e1 e2 = %.6f\n",
        t2, T[0], T[1], T[2], T[0] / T[2], e02, e1 * e2);
    EXPECT_GT(e1 * e2, 1.02 * e02);  // the zig-zag the rule must not count
    EXPECT_NEAR(s.slide.rest[0] + s.slide.rest[1] + s.slide.rest[2], total, 1e-14);
    EXPECT_NEAR(s.slide.rest[1], m.sliding.rest_min[1], 1e-12);  // still at its minimum
    EXPECT_GT(T[2], t2);                                         // material flowed through
    EXPECT_NEAR(T[0] / T[2], e02, 1e-8 * e02);                   // one law across both points
    EXPECT_LT(T[1], T[2]);                                       // the short segment held
    EXPECT_EQ(s.slide.slip[1], -1);                              // both slip towards A
    EXPECT_EQ(s.slide.slip[2], -1);
  }
}

TEST(SlidingCable, CurtainSwitch) {
  // A cable through a net node (kind net) and a plain point; NSL makes it plain bars.
  const std::string base = R"(
[solver]
dt = 1e-5
[[point]]
name = "A"
position = [0.0, 0.0, 0.0]
[[point]]
name = "P"
position = [1.0, 0.0, 0.0]
[[point]]
name = "B"
position = [2.0, 0.0, 0.0]
[[anchor]]
point = "A"
[[anchor]]
point = "B"
[[sliding_cable]]
name = "rope"
points = ["A", "P", "B"]
diameter = 0.008
friction = 0.3
[[phase]]
name = "run"
duration = 0.01
)";
  const nf::Model cef = build("curtain = \"CEF\"\n" + base);
  EXPECT_EQ(cef.sliding.size(), 1);
  EXPECT_DOUBLE_EQ(cef.sliding.mu[1], 0.3);
  EXPECT_TRUE(cef.has(nf::kSlidingFriction));
  const nf::Model cenf = build("curtain = \"CENF\"\n" + base);
  EXPECT_DOUBLE_EQ(cenf.sliding.mu[1], 0.0);
  EXPECT_TRUE(cenf.has(nf::kSliding));
  EXPECT_FALSE(cenf.has(nf::kSlidingFriction));
  const nf::Model nce = build("curtain = \"NCE\"\n" + base);  // P is not a net node: slides
  EXPECT_EQ(nce.sliding.size(), 1);
  const nf::Model nsl = build("curtain = \"NSL\"\n" + base);
  EXPECT_EQ(nsl.sliding.size(), 0);
  EXPECT_EQ(nsl.bars.size(), 2);
  EXPECT_FALSE(nsl.has(nf::kSliding));
  // The sliding stage never runs without sliding cables.
  nf::RunOptions o;
  const nf::RunResult r = nf::run(nsl, o);
  EXPECT_EQ(nsl.force_kernels.size(), 1u);  // bars only
  EXPECT_TRUE(r.completed);
}

TEST(SlidingCable, PostFrictionAppliesAtPostPointsOnly) {
  // A cable over a post's head and through a plain point: post_friction sets mu at the
  // head, friction elsewhere; without post_friction both are friction; CENF zeroes both.
  const auto scene = [](const std::string& keys) {
    return "[solver]\ndt = 1e-5\n[[post]]\nname = \"P\"\nbase = [1.0, 0.0, 0.0]\ndirection = [0.0, 0.0, 1.0]\n"
           "length = 1.0\nouter_diameter = 0.089\nwall = 0.008\n" +
           nf::test::anchored_point("A", "[0.0, 0.0, 1.0]") + nf::test::anchored_point("B", "[3.0, 0.0, 1.0]") +
           "[[point]]\nname = \"M\"\nposition = [2.0, 0.0, 1.0]\n[[sliding_cable]]\nname = \"rope\"\n"
           "points = [\"A\", \"P.head\", \"M\", \"B\"]\ndiameter = 0.008\n" +
           keys + "\n[[phase]]\nname = \"run\"\nduration = 0.01\n";
  };
  const nf::Model m = build(scene("friction = 0.3\npost_friction = 0.05"));
  EXPECT_DOUBLE_EQ(m.sliding.mu[1], 0.05);  // P.head
  EXPECT_DOUBLE_EQ(m.sliding.mu[2], 0.3);   // M
  const nf::Model same = build(scene("friction = 0.3"));
  EXPECT_DOUBLE_EQ(same.sliding.mu[1], 0.3);
  EXPECT_DOUBLE_EQ(same.sliding.mu[2], 0.3);
  const nf::Model cenf = build("curtain = \"CENF\"\n" + scene("friction = 0.3\npost_friction = 0.05"));
  EXPECT_DOUBLE_EQ(cenf.sliding.mu[1], 0.0);
  EXPECT_DOUBLE_EQ(cenf.sliding.mu[2], 0.0);
}

// A rope A -> M -> B through a frictionless fixed point M, both spans divided by
// segment_length, the 4 m span M -> B pushed 0.3 m at its middle by a driven sphere of
// 1.5 m radius. The span wraps the sphere (several of its points on its surface), the
// segments of each span share its material evenly, material slides in through M, and the
// cable's material is conserved. The wrap converges with the division to the tension of a
// string wrapped round the sphere (tangent lines and an arc): within 1.5 % at 0.25 m, 0.5 %
// at 0.125 m.
struct Wrapped {
  double tension = 0;          // [N] of the span's middle segment at the end
  double t_am = 0;             // [N] of the undivided span A -> M
  double slid = 0;             // [m] material that came in through M
  int touching = 0;            // points of the span on the sphere
  double spread = 0;           // [-] largest relative difference of the span's rest lengths
  double rest = 0, rest0 = 0;  // [m] the cable's material, at the end and built
  double analytic = 0;         // [N] the wrapped string's tension
};
Wrapped wrap(double seg) {
  const std::string scene = std::string(R"(
[solver]
dt = 1e-5
gravity = [0.0, 0.0, 0.0]
)") + nf::test::anchored_point("A", "[-2.0, 0.0, 0.0]") +
                            nf::test::anchored_point("M", "[0.0, 0.0, 0.0]") +
                            nf::test::anchored_point("B", "[4.0, 0.0, 0.0]") + R"(
[[sliding_cable]]
name = "rope"
points = ["A", "M", "B"]
diameter = 0.012
friction = 0.0
segment_length = )" + std::to_string(seg) +
                            "\n" + nf::test::sphere_boulder("ball", 1.5, 100.0, "[2.0, 0.0, 5.0]") + R"(
[contact]
friction = 0.0
damping_ratio = 0.3
)" +
                            nf::test::impact_phase("push", "ball", "[2.0, 0.0, 0.0]", "[0.0, 0.0, -1.0]", 0.1, 3.0,
                                                   "gap = 0.001\ndriven = true\n");
  const nf::Model m = build(scene);
  const int n = m.sliding.segments(), iM = m.sliding.unit_first[1];  // M: segment iM's first point
  EXPECT_EQ(n, static_cast<int>(std::lround(6.0 / seg)));
  EXPECT_EQ(m.nodes.name[m.sliding.n0[iM]], "M");
  EXPECT_EQ(m.nodes.name[m.sliding.n1[0]], "rope[1]");  // the first dividing point
  const nf::RunResult r = nf::run(m, nf::RunOptions{});
  EXPECT_TRUE(r.completed) << r.message;
  const nf::State& s = r.state;
  const nf::Vec3 c = s.bx[0];
  Wrapped w;
  for (int k = iM; k + 1 < n; ++k) {
    const double gap = (s.x[m.sliding.n1[k]] - c).norm() - 1.5;  // [m] from the sphere's surface
    if (gap < seg * seg / (8 * 1.5) + 1e-3) ++w.touching;        // a chord's sagitta: the segments lie on it
    EXPECT_GT(gap, -0.01) << m.nodes.name[m.sliding.n1[k]];      // none deep inside
  }
  double lo = 1e300, hi = 0;
  for (int k = iM; k < n; ++k) lo = std::min(lo, s.slide.rest[k]), hi = std::max(hi, s.slide.rest[k]);
  w.spread = (hi - lo) / lo;
  for (int k = 0; k < n; ++k) w.rest += s.slide.rest[k];
  for (double l : m.sliding.rest0) w.rest0 += l;
  w.tension = s.slide.tension[(iM + n) / 2];
  w.t_am = s.slide.tension[iM - 1];
  w.slid = s.slide.slipped[iM];
  // The string M -> B round the sphere (centre c in the plane y = 0): two tangents of
  // length sqrt(d^2 - R^2) and the arc between the tangent points, 2 R beta.
  const double R = 1.5, dx = 2.0, dz = c.z(), d = std::hypot(dx, dz);
  const double beta = std::acos(dz / d) - std::acos(R / d);              // [rad] from the lowest point
  const double len = 2.0 + 2 * std::sqrt(d * d - R * R) + 2 * R * beta;  // [m] A -> M -> B
  const double ea = m.sliding.ea[0];
  w.analytic = ea * (len - w.rest0) / w.rest0;
  return w;
}

TEST(SlidingCable, SegmentLengthDividesASpanThatThenWrapsTheBlock) {
  const Wrapped a = wrap(0.25), b = wrap(0.125);
  for (const Wrapped* w : {&a, &b}) {
    EXPECT_GE(w->touching, 3);
    EXPECT_LT(w->spread, 1e-12);  // one rest length along the span M -> B
    EXPECT_NEAR(w->rest, w->rest0, 1e-12 * w->rest0);
    EXPECT_GT(w->slid, 1e-3);                             // material came in through M
    EXPECT_NEAR(w->t_am, w->tension, 0.02 * w->tension);  // frictionless at M
  }
  EXPECT_NEAR(a.tension, a.analytic, 0.015 * a.analytic);  // the wrapped string
  EXPECT_NEAR(b.tension, b.analytic, 0.005 * b.analytic);
  EXPECT_LT(std::abs(b.tension - b.analytic), std::abs(a.tension - a.analytic));
  std::printf("wrapped tension: %.1f N (0.25 m), %.1f N (0.125 m), string %.1f N; slid %.4f m\n", a.tension, b.tension,
              b.analytic, b.slid);
}

// A cable whose only interior points divide its span is a chain of bars (nothing slides).
TEST(SlidingCable, SegmentLengthAloneBuildsBars) {
  const nf::Model m = build(nf::test::anchored_point("A", "[0.0, 0.0, 0.0]") +
                            nf::test::anchored_point("B", "[4.0, 0.0, 0.0]") + "[solver]\ndt = 1e-5\n" +
                            "[[sliding_cable]]\nname = \"rope\"\npoints = [\"A\", \"B\"]\ndiameter = 0.012\n"
                            "segment_length = 0.5\n[[phase]]\nname = \"run\"\nduration = 0.01\n");
  EXPECT_EQ(m.sliding.segments(), 0);
  ASSERT_EQ(m.bars.size(), 8);
}

// A 10 m span hanging from a frictionless fixed point M, fed by a vertical 5 m leg to the
// anchor B below M, divided by 0.5 m. At rest it is a catenary: its 19 points evenly
// spaced (not beads slid down to its low point) and at the catenary of its own horizontal
// tension H, z(x) = (H / w) (cosh(w (x - L/2) / H) - cosh(w L / (2 H))), within 1 % of the
// sag.
TEST(SlidingCable, DividedSpanHangsAsACatenaryWithEvenPoints) {
  const std::string scene = nf::test::anchored_point("A", "[0.0, 0.0, 0.0]") +
                            nf::test::anchored_point("M", "[10.0, 0.0, 0.0]") +
                            nf::test::anchored_point("B", "[10.0, 0.0, -5.0]") + R"(
[solver]
dt = 2e-5
[[sliding_cable]]
name = "rope"
points = ["A", "M", "B"]
diameter = 0.016
youngs_modulus = 100e9
linear_density = 1.6
pretension = 2000.0
friction = 0.0
segment_length = 0.5
[[phase]]
name = "settle"
type = "equilibrium"
duration = 6.0
damping = 30.0
residual_tol = 1e-4
)";
  const nf::Model m = build(scene);
  ASSERT_EQ(m.sliding.segments(), 30);
  const nf::RunResult r = nf::run(m, nf::RunOptions{});
  ASSERT_TRUE(r.completed) << r.message;
  const nf::State& s = r.state;
  const nf::Vec3 d0 = s.x[m.sliding.n1[0]] - s.x[m.sliding.n0[0]];
  const double H = s.slide.tension[0] * d0.x() / d0.norm();  // [N] horizontal tension
  const double w = 1.6 * kG, L = 10.0;                       // [N/m], [m]
  const double sag = H / w * (std::cosh(w * L / (2 * H)) - 1);
  double lo = 1e300, hi = 0, err = 0;
  for (int k = 0; k < 20; ++k) {
    const double len = (s.x[m.sliding.n1[k]] - s.x[m.sliding.n0[k]]).norm();
    lo = std::min(lo, len), hi = std::max(hi, len);
    if (k == 0) continue;
    const nf::Vec3 p = s.x[m.sliding.n0[k]];
    const double z = H / w * (std::cosh(w * (p.x() - L / 2) / H) - std::cosh(w * L / (2 * H)));
    err = std::max(err, std::abs(p.z() - z));
  }
  EXPECT_LT(hi / lo, 1.01);  // evenly spaced
  EXPECT_LT(err, 0.01 * sag) << "sag " << sag << " m, H " << H << " N";
  // At M the law holds between the two spans' rms tensions EA (R / l - 1), R the rms of
  // their segments' lengths (the derivative of each span's energy in its material): the
  // tensions just beside M differ by the spans' own weight along them, about half the leg's.
  auto rms_tension = [&](int a, int b) {
    double sq = 0;
    for (int k = a; k < b; ++k) sq += std::pow((s.x[m.sliding.n1[k]] - s.x[m.sliding.n0[k]]).norm(), 2);
    return m.sliding.ea[0] * (std::sqrt(sq / (b - a)) / s.slide.rest[a] - 1);
  };
  const double r_span = rms_tension(0, 20), r_leg = rms_tension(20, 30);
  EXPECT_NEAR(r_leg, r_span, 1e-3 * r_span);
  const double t_span = s.slide.tension[19], t_leg = s.slide.tension[20];
  EXPECT_NEAR(t_leg - t_span, 0.5 * w * 5.0, 0.25 * 0.5 * w * 5.0);
  std::printf("catenary: H %.1f N, sag %.4f m, largest error %.2e m, spacing %.4f, T beside M: span %.1f, leg %.1f N\n",
              H, sag, err, hi / lo, t_span, t_leg);
}

}  // namespace
