// The procedure runner: what it does on its own initiative during the phases.
#include "procedures/runner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "model/builder.h"
#include "scene/reader.h"
#include "scene_snippets.h"

namespace nf {
namespace {

Model build(const std::string& text) { return build_model(SceneDoc::parse(text, "runner.toml")); }

// A sphere launched past a short cable (nothing in its way) along -y, then a hold: the
// hold (undamped: the ledger then closes to round-off) takes the block out once it is
// beyond every node, books its energy as external, reports it as passed through, and says so.
TEST(Runner, BlockThroughTheNetIsTakenOutOfTheHold) {
  const Model m = build(R"(
[solver]
dt = 1e-4
gravity = [0.0, -9.81, 0.0]
)" + test::anchored_cable("[0.0, 0.0, 0.0]", "[2.0, 0.0, 0.0]", 4, 0.012) +
                        test::sphere_boulder("block", 0.2, 100.0, "[1.0, 20.0, 3.0]") + R"(
[[phase]]
name = "impact"
type = "impact"
duration = 0.05
boulder = "block"
target = [1.0, 0.0, 3.0]
direction = [0.0, -1.0, 0.0]
speed = 20.0
[[phase]]
name = "hold"
type = "equilibrium"
duration = 2.0
)");
  RunOptions o;
  const RunResult r = run(m, o);
  ASSERT_TRUE(r.completed) << r.message;
  const auto& hold = r.summary["phases"][1];
  EXPECT_TRUE(hold["boulder_passed"].get<bool>());
  EXPECT_FALSE(hold["boulder_stopped"].get<bool>());
  EXPECT_GT(hold["boulder_speed_m_s"].get<double>(), 19.0);
  EXPECT_FALSE(r.state.active[0]);
  bool said = false;
  for (const auto& w : r.summary["warnings"]) said = said || w.get<std::string>().find("went through the net") != std::string::npos;
  EXPECT_TRUE(said) << r.summary["warnings"].dump();
  // Taken out within about 1.2 m / 20 m/s of the hold's start (frames at 500 Hz), not at its end.
  EXPECT_LT(r.state.t, 2.06);
  EXPECT_LT(std::abs(r.summary["energy"]["balance_error_rel"].get<double>()), 1e-6);
}

// A driven sphere (a winch pulling it at 0.05 m/s) pushes the middle of a cable between
// two anchors, no gravity (the contact dashpot stills the light node's ringing, which would
// otherwise ride on the slow pull): its speed stays exactly the drive speed, its force sensor reads
// the string's closed-form reaction F = 2 T sin(theta) at the deflection the node reached,
// and the driver's work, booked as external, closes the ledger.
TEST(Runner, DrivenBoulderKeepsItsSpeedAndItsSensorReadsTheReaction) {
  const Model m = build(R"(
[solver]
dt = 2e-5
gravity = [0.0, 0.0, 0.0]
)" + test::anchored_cable("[-1.0, 0.0, 0.0]", "[1.0, 0.0, 0.0]", 2, 0.01, "linear_density = 0.5\n") +
                        test::sphere_boulder("block", 0.1, 50.0, "[0.0, 0.0, 5.0]") + R"(
[contact]
friction = 0.5
damping_ratio = 0.3
[[sensor]]
name = "pull"
boulder = "block"
[[phase]]
name = "pull"
type = "impact"
duration = 4.0
boulder = "block"
target = [0.0, 0.0, 0.0]
direction = [0.0, 0.0, -1.0]
speed = 0.05
gap = 0.001
driven = true
)");
  const RunResult r = run(m, RunOptions{});
  ASSERT_TRUE(r.completed) << r.message;
  EXPECT_EQ(r.state.bv[0], Vec3(0, 0, -0.05));  // bit for bit
  const int mid = m.cables[0].nodes[1];
  const double d = -r.state.x[mid].z();  // [m] the node's deflection
  EXPECT_GT(d, 0.19);                    // 0.2 m of travel less the contact penetration
  const double ea = m.bars.ea[0], half = 1.0;
  const double len = std::hypot(half, d), T = ea * (len - half) / half;
  // The anchors hold what the sphere pushes (quasi-static: the light string is in balance);
  // the string's own closed form 2 T sin(theta) at the node's deflection bounds it from
  // below (the sphere touches the segments a little beyond the node).
  const Vec3 held = r.state.reaction[0] + r.state.reaction[1];
  const double reading = r.summary["phases"][0]["sensors"]["pull"]["max_tension_N"].get<double>();
  EXPECT_NEAR(reading, held.norm(), 0.005 * held.norm());
  EXPECT_NEAR(held.z(), held.norm(), 1e-6 * held.norm());  // straight along the pull
  EXPECT_GT(reading, 2 * T * d / len);
  EXPECT_LT(reading, 1.1 * 2 * T * d / len);
  // The driver's work went into elastic energy (quasi-static: the node barely moves), most
  // of it the string's, the rest the contact spring's.
  const auto& e = r.summary["energy"];
  const double work = e["external_J"].get<double>() - 0.5 * 50 * 0.05 * 0.05;  // launch KE out
  const double string = 2 * 0.5 * ea / half * (len - half) * (len - half);
  EXPECT_NEAR(work, e["elastic_J"].get<double>(), 0.005 * work);
  EXPECT_GT(string, 0.95 * work);
  EXPECT_LT(std::abs(r.summary["energy"]["balance_error_rel"].get<double>()), 1e-3);
}

}  // namespace
}  // namespace nf
