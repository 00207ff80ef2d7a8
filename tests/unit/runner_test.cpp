// The procedure runner: what it does on its own initiative during the phases.
#include "procedures/runner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "model/builder.h"
#include "scene/reader.h"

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
[[point]]
name = "a"
position = [0.0, 0.0, 0.0]
[[point]]
name = "b"
position = [2.0, 0.0, 0.0]
[[anchor]]
point = "a"
[[anchor]]
point = "b"
[[cable]]
name = "c"
points = ["a", "b"]
segments = 4
diameter = 0.012
[[boulder]]
name = "block"
shape = "sphere"
radius = 0.2
mass = 100.0
position = [1.0, 20.0, 3.0]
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

}  // namespace
}  // namespace nf
