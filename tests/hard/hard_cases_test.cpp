// Hard cases (ctest label `hard`): impacts that push the small barrier out of its comfort
// zone. Each must finish with no NaN, an energy balance error under 1 %, bounded forces,
// and, where the physics leaves the model's range, a clear statement of it in summary.json
// (rings torn, stroke exhausted, block through the net). barrier_small keeps each case to
// a few seconds; the same cases on barrier A are for the benchmarks, not for CI.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "model/builder.h"
#include "procedures/runner.h"
#include "scene/reader.h"
#include "model/stable_dt.h"

namespace nf {
namespace {

const std::string kScene = std::string(NETFALL_SOURCE_DIR) + "/templates/scenes/barrier_small.toml";

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Model build(const std::string& extra, const std::vector<std::string>& sets) {
  SceneDoc doc = SceneDoc::parse(slurp(kScene) + "\n" + extra, "barrier_small.toml");
  for (const std::string& s : sets) doc.apply_override(s);
  return build_model(doc);
}

struct Outcome {
  RunResult r;
  std::string warnings;  // all of summary.json's warnings, one per line
};

// Runs the case and checks what every hard case must satisfy.
Outcome run_case(const char* name, const Model& m) {
  Outcome o;
  o.r = run(m, RunOptions{});
  const RunResult& r = o.r;
  EXPECT_TRUE(r.completed) << name << ": " << r.message;
  EXPECT_FALSE(r.unstable) << name << ": " << r.message;
  for (const Vec3& x : r.state.x) EXPECT_TRUE(x.allFinite()) << name << ": a node position is not finite";
  double tmax = 0;  // [N] largest force in a cable-like element at the end
  for (double t : r.state.tension) tmax = std::max(tmax, t);
  for (double t : r.state.slide.tension) tmax = std::max(tmax, t);
  EXPECT_TRUE(std::isfinite(tmax)) << name;
  EXPECT_LT(tmax, 5e6) << name << ": a cable force above 5 MN (the cables' rupture is far below)";
  const double bal = r.summary["energy"]["balance_error_rel"].get<double>();
  EXPECT_LT(std::abs(bal), 0.01) << name;
  for (const auto& w : r.summary["warnings"]) o.warnings += w.get<std::string>() + "\n";
  const auto& imp = r.summary["phases"][1];
  std::printf(
      "[hard] %-22s %7lld steps, balance %.2e, max deflection %.2f m, rings torn %d, stopped %s, "
      "passed %s; %zu warnings\n",
      name, static_cast<long long>(r.summary["steps"].get<int64_t>()), bal, imp.value("max_deflection_m", 0.0),
      imp.value("rings_broken", 0), imp["boulder_stopped"].dump().c_str(), imp["boulder_passed"].dump().c_str(),
      r.summary["warnings"].size());
  for (const auto& w : r.summary["warnings"]) std::printf("[hard]     warning: %s\n", w.get<std::string>().c_str());
  return o;
}

// The reference: barrier_small as it stands (5 kJ at the centre), run once for the cases
// that compare with it.
const Outcome& central() {
  static const Outcome o = [] {
    Outcome c;
    c.r = run(build("", {}), RunOptions{});
    return c;
  }();
  return o;
}

const nlohmann::json& impact(const Outcome& o) { return o.r.summary["phases"][1]; }
double post_load(const Outcome& o, const char* post) {
  return impact(o)["posts"][post]["max_compression_N"].get<double>();
}
double devices(const Outcome& o, std::initializer_list<const char*> names) {  // [m] summed
  double sum = 0;
  for (const char* n : names) sum += impact(o)["devices"][n].get<double>();
  return sum;
}
double energy(const Outcome& o, const char* term) { return impact(o)["energy"].value(term, 0.0); }

// Twice the energy with short strokes: every device reaches its stroke and blocks (K3).
TEST(Hard, TwiceTheEnergyDrivesTheBrakesToBlockage) {
  std::vector<std::string> sets = {"phase.1.speed=14.142"};
  for (int d = 0; d < 4; ++d) sets.push_back("dissipator." + std::to_string(d) + ".stroke=0.05");
  const Outcome o = run_case("twice energy, blockage", build("", sets));
  EXPECT_NE(o.warnings.find("end of stroke reached (blockage)"), std::string::npos) << o.warnings;
}

// Rings ten times weaker than R275: the ball tears the net and goes through. The run must
// say so (which rings, when, and that the block went through) and keep its ledger closed.
TEST(Hard, WeakRingsTornAndBlockThrough) {
  const Outcome o =
      run_case("weak rings, torn", build("[[ring_type]]\nname = \"R275\"\ndiameter = 0.275\nwindings = 4\n"
                                         "wire_diameter = 0.002\nultimate_tension = 2.33e3\n",
                                         {"phase.1.speed=20.0"}));
  const auto& imp = o.r.summary["phases"][1];
  const int torn = imp["rings_broken_phase"].get<int>();
  EXPECT_GT(torn, 0);
  ASSERT_EQ(imp["rings_broken_list"].size(), static_cast<size_t>(torn));
  double t_prev = 0;
  for (const auto& r : imp["rings_broken_list"]) {
    EXPECT_GE(r["t_s"].get<double>(), t_prev);  // in order of rupture
    EXPECT_GT(r["peak_N"].get<double>(), 2.33e3);
    t_prev = r["t_s"].get<double>();
  }
  EXPECT_TRUE(imp["boulder_passed"].get<bool>());
  EXPECT_NE(o.warnings.find("ring(s) torn, the first at"), std::string::npos) << o.warnings;
  EXPECT_NE(o.warnings.find("went through the barrier"), std::string::npos) << o.warnings;
}

// Next to P1 the block is held in less depth than at the centre and P1 carries more
// than P2.
TEST(Hard, ImpactNextToAPost) {
  const Outcome o = run_case("next to a post", build("", {"phase.1.target=[0.25, 0.0, 0.55]"}));
  EXPECT_TRUE(impact(o)["boulder_stopped"].get<bool>());
  EXPECT_LT(impact(o)["max_deflection_m"].get<double>(), impact(central())["max_deflection_m"].get<double>());
  EXPECT_GT(post_load(o, "P1"), post_load(o, "P2"));
}

// At the top edge, 0.03 m under the upper cable (at the post heads, 1.1 m), the block
// drags that cable down (its 5 kN devices feed it, the lower cable's do not move), the
// net's top border folds under the block along the net's plane and the block goes over
// it: summary.json says so. The edge of the held cases lies 0.04-0.05 m under the cable
// and moves with the pre-test state (docs/limits.md); 0.03 m is past it.
TEST(Hard, ImpactOnTheTopEdge) {
  const Model m = build("", {"phase.1.target=[1.25, 0.0, 1.07]"});
  const Outcome o = run_case("top edge", m);
  EXPECT_TRUE(impact(o)["boulder_passed"].get<bool>());
  EXPECT_NE(o.warnings.find("went through the barrier"), std::string::npos) << o.warnings;
  EXPECT_GT(devices(o, {"UL", "UR"}), devices(o, {"LL", "LR"}));
  // The net's top row across the block's width (radius 0.2 m) ends below its centre.
  const Vec3 b = o.r.state.bx[0];  // [m]
  double z_top = -1e300;           // [m] the highest of those nodes along the net's height
  int n = 0;
  for (int i = 0; i < m.nodes.size(); ++i)
    if (m.nodes.name[i].rfind("net[", 0) == 0 && m.nodes.name[i].find(",6]") != std::string::npos &&
        std::abs(o.r.state.x[i].x() - b.x()) < 0.2)
      z_top = std::max(z_top, o.r.state.x[i].z()), ++n;
  EXPECT_GE(n, 2);
  EXPECT_LT(z_top, b.z());
}

// Frictionless sliding lets the cables feed the devices more, and what it books as
// sliding friction is only the booking's own integration error (0.34 J here against
// 692 J at mu = 0.3: under 0.1 % of it).
TEST(Hard, FrictionlessSliding) {
  const Outcome o = run_case("frictionless (CENF)", build("", {"curtain=\"CENF\""}));
  EXPECT_GT(energy(central(), "sliding_friction_J"), 0.01 * energy(central(), "external_J"));
  EXPECT_LT(std::abs(energy(o, "sliding_friction_J")), 1e-3 * energy(central(), "sliding_friction_J"));
  EXPECT_GT(devices(o, {"UL", "UR", "LL", "LR"}), devices(central(), {"UL", "UR", "LL", "LR"}));
}

TEST(Hard, FrictionOneOnEverySlidingCable) {
  std::vector<std::string> sets;
  for (int c = 0; c < 4; ++c) sets.push_back("sliding_cable." + std::to_string(c) + ".friction=1.0");
  const Outcome o = run_case("mu = 1", build("", sets));
  // More friction, more of the energy in it and less through the devices.
  EXPECT_GT(energy(o, "sliding_friction_J"), energy(central(), "sliding_friction_J"));
  EXPECT_LT(devices(o, {"UL", "UR", "LL", "LR"}), devices(central(), {"UL", "UR", "LL", "LR"}));
}

// A ring bundle 20 times softer than steel wire: long tensile phase, big pocket.
TEST(Hard, VerySoftRings) {
  const Outcome o =
      run_case("very soft rings", build("[[ring_type]]\nname = \"R275\"\ndiameter = 0.275\nwindings = 4\n"
                                        "wire_diameter = 0.002\nultimate_tension = 23.3e3\nwire_youngs = 10e9\n",
                                        {}));
  EXPECT_TRUE(impact(o)["boulder_stopped"].get<bool>());
  EXPECT_EQ(impact(o)["rings_broken_phase"].get<int>(), 0);
}

// At 0.9 of the estimated critical step. The estimate takes the sliding segments at their
// initial lengths, and sliding shortens them (EA / l grows): before the builder limited
// each segment's shortening to what the step allows (sliding_cable::limit_shortening) this
// case went unstable in the impact. Now it must run like the others, some segments held at
// their step-limited minimum.
TEST(Hard, TimeStepAtNineTenthsOfCritical) {
  const Model m0 = build("", {});
  const double dtc = estimate_stable_step(m0).dt_critical;
  char set[64];
  std::snprintf(set, sizeof set, "solver.dt=%.17g", 0.9 * dtc);
  const Model m = build("", {set});
  std::printf("[hard] dt = %.4g s (0.9 of the critical %.4g s)\n", m.dt, dtc);
  EXPECT_GT(m.sliding.step_limited, 0);
  const Outcome o = run_case("dt 0.9 critical", m);
  EXPECT_EQ(o.r.summary["sliding_step_limited_segments"].get<int>(), m.sliding.step_limited);
  // The same impact at the scene's step: the large step changes the elongation little.
  const RunResult fine = run(m0, RunOptions{});
  ASSERT_TRUE(fine.completed) << fine.message;
  const double a = o.r.summary["phases"][1]["max_deflection_m"].get<double>();
  const double b = fine.summary["phases"][1]["max_deflection_m"].get<double>();
  std::printf("[hard] dt 0.9 critical: max deflection %.4f m against %.4f m at dt = %.3g s\n", a, b, m0.dt);
  EXPECT_NEAR(a, b, 0.05 * b);
}

// The ball laid on the top cable, rolling and sliding along it at 8 m/s.
TEST(Hard, BlockSlidingAlongTheTopCable) {
  SceneDoc doc = SceneDoc::parse(slurp(kScene), "barrier_small.toml");
  for (const char* k : {"target", "direction", "speed", "gap"}) ASSERT_TRUE(doc.erase(std::string("phase.1.") + k));
  doc.apply_override("phase.1.position=[0.3, 0.25, 1.1]");
  doc.apply_override("phase.1.velocity=[8.0, -0.5, 0.0]");
  const Outcome o = run_case("along the top cable", build_model(doc));
  // It runs along the barrier over the top, neither held nor through the net.
  EXPECT_FALSE(impact(o)["boulder_stopped"].get<bool>());
  EXPECT_FALSE(impact(o)["boulder_passed"].get<bool>());
  EXPECT_GT(o.r.state.bx[0].x(), 1.0);
}

// A ball 3 m across on a 2.5 m x 1.1 m module.
TEST(Hard, BlockLargerThanTheModule) {
  // Launched clear of the barrier, 2.5 m upstream of the net: a 3 m ball meets the anchor
  // cables that run upstream from the post heads first, and they (cables cannot break)
  // hold it before it reaches the net.
  const Outcome o =
      run_case("larger than the module",
               build("", {"boulder.0.radius=1.5", "boulder.0.mass=500.0", "phase.1.speed=20.0", "phase.1.gap=2.5",
                          "phase.1.duration=0.5", "boulder.0.position=[1.25, 30.0, 0.55]"}));
  EXPECT_GT(impact(o)["first_contact_s"].get<double>(), impact(o)["t_start"].get<double>() + 0.01);
  EXPECT_FALSE(impact(o)["boulder_passed"].get<bool>());
}

// The same ball launched at the net's default gap starts 0.6 m into the anchor cables: the
// penalty would throw them out at thousands of m/s, so the launch is refused, naming what
// it is in.
TEST(Hard, BoulderLaunchedIntoTheBarrierIsRefused) {
  const RunResult r = run(build("", {"boulder.0.radius=1.5", "boulder.0.mass=500.0", "phase.1.speed=6.0",
                                     "boulder.0.position=[1.25, 30.0, 0.55]"}),
                          RunOptions{});
  EXPECT_FALSE(r.completed);
  EXPECT_FALSE(r.unstable);
  EXPECT_NE(r.message.find("phase 'impact': boulder 'ball' is launched into the barrier, segment '"), std::string::npos)
      << r.message;
  EXPECT_NE(r.message.find("m deep): launch it clear of every element"), std::string::npos) << r.message;
  EXPECT_EQ(r.summary["status"], "stopped");
  EXPECT_EQ(r.summary["phases"][1]["steps"], 0);
}

// Fifteen launches with removal in between (the repeated-impact study, short holds).
TEST(Hard, FifteenRepeatedLaunches) {
  SceneDoc doc = SceneDoc::parse(slurp(kScene), "barrier_small.toml");
  doc.erase("phase");
  for (const char* s :
       {"test.protocol=\"repeat\"", "test.launches=15", "test.removal=true", "test.boulder=\"ball\"",
        "test.target=[1.25, 0.0, 0.55]", "test.direction=[0.0, -1.0, 0.0]", "test.speed=10.0",
        "test.equilibrium_time=1.0", "test.impact_time=0.25", "test.hold_time=0.2", "test.removal_time=0.2"})
    doc.apply_override(s);
  const Model m = build_model(doc);
  ASSERT_EQ(m.phases.size(), 1u + 15 * 3 - 1);  // no removal after the last launch
  const Outcome o = run_case("15 launches", m);
  // Every launch reached the net.
  int contacts = 0;
  for (const auto& p : o.r.summary["phases"])
    if (p["type"] == "impact" && p["first_contact_s"].is_number()) ++contacts;
  EXPECT_EQ(contacts, 15);
}

}  // namespace
}  // namespace nf
