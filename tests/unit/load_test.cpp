// [[load]] (core/components/load.*): the time functions; a free point mass pushed by a
// constant force against x = F t^2 / (2 m) with the load's work in the ledger; a ramp
// load hanging on a cable relaxed to its static elongation F L / (E A); the sensor; bad
// tables named at their key.
#include "components/load.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "components/registry.h"
#include "model/builder.h"
#include "procedures/runner.h"
#include "scene/reader.h"
#include "scene/scene.h"

namespace nf {
namespace {

Model model_from(const std::string& text) { return build_model(SceneDoc::parse(text, "load.toml")); }

std::string build_error(const std::string& text) {
  try {
    model_from(text);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

// A 2 kg point, no gravity, pushed along x by `load_keys` for 1 s.
std::string free_mass(const std::string& load_keys) {
  return R"(
[solver]
dt = 1e-3
gravity = [0.0, 0.0, 0.0]

[[point]]
name = "mass"
position = [0.0, 0.0, 0.0]
mass = 2.0

[[load]]
name = "push"
nodes = ["mass"]
force = [10.0, 0.0, 0.0]
)" + load_keys +
         R"(

[[sensor]]
name = "F"
load = "push"

[[phase]]
name = "push"
duration = 1.0
)";
}

TEST(Load, TimeFunctions) {
  const Model m = model_from(free_mass("") + R"(
[[load]]
name = "ramp"
nodes = ["mass"]
force = [0.0, 1.0, 0.0]
time = "ramp"
start = 0.5
duration = 2.0

[[load]]
name = "table"
nodes = ["mass"]
force = [0.0, 0.0, 1.0]
time = "table"
times = [1.0, 2.0, 4.0]
factors = [0.5, 1.5, -1.0]
)");
  const load::Loads& L = *m.slots.get<load::Loads>();
  ASSERT_EQ(L.size(), 3);
  EXPECT_EQ(load::factor(L, 0, 0.0), 1.0);
  EXPECT_EQ(load::factor(L, 0, 7.0), 1.0);
  EXPECT_EQ(load::factor(L, 1, 0.2), 0.0);  // before the ramp
  EXPECT_EQ(load::factor(L, 1, 1.5), 0.5);  // half way
  EXPECT_EQ(load::factor(L, 1, 3.0), 1.0);  // held after it
  EXPECT_EQ(load::factor(L, 2, 0.0), 0.5);  // held before the first row
  EXPECT_EQ(load::factor(L, 2, 1.5), 1.0);  // between rows, linear
  EXPECT_EQ(load::factor(L, 2, 3.0), 0.25);
  EXPECT_EQ(load::factor(L, 2, 9.0), -1.0);  // held after the last
}

// Velocity Verlet integrates a constant force exactly: only round-off separates the run
// from the closed form, and the load's work is the kinetic energy it gave.
TEST(Load, ConstantForceOnAFreeMass) {
  const Model m = model_from(free_mass(""));
  const RunResult r = run(m, RunOptions{});
  ASSERT_TRUE(r.completed) << r.message;
  const double F = 10, mass = 2, t = 1;
  EXPECT_NEAR(r.state.x[0].x(), F * t * t / (2 * mass), 1e-12);
  EXPECT_NEAR(r.state.v[0].x(), F * t / mass, 1e-12);
  const double ke = 0.5 * mass * std::pow(F * t / mass, 2);  // 25 J
  const nlohmann::json& e = r.summary["energy"];
  EXPECT_NEAR(e["kinetic_J"].get<double>(), ke, 1e-9 * ke);
  EXPECT_NEAR(e["external_J"].get<double>(), ke, 1e-9 * ke);  // the load's work, booked as external
  EXPECT_LT(e["balance_error_rel"].get<double>(), 1e-9);
  const nlohmann::json& l = r.summary["phases"][0]["loads"]["push"];
  EXPECT_NEAR(l["work_J"].get<double>(), ke, 1e-9 * ke);
  EXPECT_EQ(l["force_N"].get<double>(), F);
  EXPECT_EQ(r.summary["phases"][0]["sensors"]["F"]["max_tension_N"].get<double>(), F);
  ASSERT_EQ(m.sensors.size(), 1);
  EXPECT_STREQ(component_kinds()[m.sensors.kind[0]].name, "load");
  EXPECT_EQ(m.sensors.target[0], "load 'push'");
}

// A ramp load (0 -> 20 kN over 0.5 s) on a 2 m, 12 mm cable hanging from an anchor,
// relaxed: the cable stretches F L / (E A) and carries F. No gravity, so no weight scales the
// residual: the phase runs its 3 s.
TEST(Load, RampOnACableRelaxesToTheStaticElongation) {
  const std::string text = R"(
[solver]
dt = 2e-5
gravity = [0.0, 0.0, 0.0]

[[point]]
name = "top"
position = [0.0, 0.0, 2.0]

[[point]]
name = "end"
position = [0.0, 0.0, 0.0]
mass = 5.0

[[anchor]]
point = "top"

[[cable]]
name = "rope"
points = ["top", "end"]
segments = 1
diameter = 0.012

[[load]]
name = "pull"
nodes = ["end"]
force = [0.0, 0.0, -20e3]
time = "ramp"
duration = 0.5

[[sensor]]
name = "T"
cable = "rope"

[[phase]]
name = "settle"
type = "equilibrium"
duration = 3.0
damping = 200.0
residual_tol = 1e-6
)";
  const Model m = model_from(text);
  const RunResult r = run(m, RunOptions{});
  ASSERT_TRUE(r.completed) << r.message;
  const double F = 20e3, L = 2, EA = 100e9 * M_PI / 4 * 0.012 * 0.012;
  const double u = F * L / EA;  // 3.5 mm
  EXPECT_NEAR(-r.state.x[1].z(), u, 1e-3 * u);
  EXPECT_NEAR(r.state.tension[0], F, 1e-3 * F);
  // The ramp is slow against the mass's period (5 ms): the load grows with the stretch, so
  // its work is F u / 2, and it is what the cable stores.
  const double w = r.summary["phases"][0]["loads"]["pull"]["work_J"].get<double>();
  EXPECT_NEAR(w, 0.5 * F * u, 1e-2 * 0.5 * F * u);
  EXPECT_NEAR(r.summary["energy"]["elastic_J"].get<double>(), 0.5 * F * u, 1e-2 * 0.5 * F * u);
  EXPECT_LT(r.summary["energy"]["balance_error_rel"].get<double>(), 1e-3);
}

TEST(Load, BadTablesAreNamedAtTheirKey) {
  struct Case {
    const char* keys;
    const char* message;
  };
  const Case cases[] = {
      {"time = \"ramp\"\n", "load[0].duration: missing required key"},
      {"start = 1.0\n", "load[0].start: 'start' belongs to time = \"ramp\""},
      {"time = \"table\"\ntimes = [0.0, 1.0]\nfactors = [1.0]\n",
       "load[0].factors: expected as many factors as times (2), got 1"},
      {"time = \"table\"\ntimes = [1.0, 1.0]\nfactors = [1.0, 2.0]\n", "load[0].times: expected increasing times"},
      {"time = \"sine\"\n", "load[0].time:"},
  };
  for (const Case& c : cases) {
    const std::string err = build_error(free_mass(c.keys));
    EXPECT_NE(err.find(c.message), std::string::npos) << c.keys << " -> " << err;
    EXPECT_NE(err.find("load.toml:"), std::string::npos) << err;  // the file and line
  }
  std::string text = free_mass("");
  text.replace(text.find("nodes = [\"mass\"]"), 16, "nodes = [\"nowhere\"]");
  EXPECT_NE(build_error(text).find("load[0].nodes: unknown point or group \"nowhere\""), std::string::npos)
      << build_error(text);
}

// Its dossier row: the run's summary.json lists the load ("kit"), the report's kit table
// shows it (and does not list [[load]] among the scene's other tables), run.h5 names the
// sensor's kind.
TEST(Load, DossierRow) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "netfall_load_dossier";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scene = dir / "load.toml";
  std::ofstream(scene) << free_mass("time = \"ramp\"\nduration = 0.5\n");
  const fs::path run = dir / "run";
  auto sh = [](const std::string& cmd) {
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  const std::string bin = NETFALL_BIN;
  ASSERT_EQ(sh(bin + " run " + scene.string() + " --quiet --out " + run.string() + " > /dev/null 2>&1"), 0);
  ASSERT_EQ(sh(bin + " report " + run.string() + " > /dev/null 2>&1"), 0);
  std::ifstream sj(run / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(sj);
  const std::string spec =
      "F = 10.0 N along (1.00, 0.00, 0.00) on each node, ramped from 0 at 0.000 s to full at "
      "0.500 s";
  int loads = 0;
  for (const auto& row : j["kit"])
    if (row["table"] == "load") {
      ++loads;
      EXPECT_EQ(row["kind"], "Load");
      EXPECT_EQ(row["spec"], spec);
    }
  EXPECT_EQ(loads, 1);
  std::stringstream html;
  html << std::ifstream(run / "dossier.html").rdbuf();
  EXPECT_NE(html.str().find(spec), std::string::npos);
  EXPECT_EQ(html.str().find("load (1 tables)"), std::string::npos);
  fs::remove_all(dir);
}

// A scene without loads never runs the kind.
TEST(Load, AbsentLoadsDoNotRun) {
  std::string text = free_mass("");
  text.erase(text.find("[[load]]"), text.find("[[sensor]]") - text.find("[[load]]"));
  text.erase(text.find("[[sensor]]"), text.find("[[phase]]") - text.find("[[sensor]]"));
  const Model m = model_from(text);
  EXPECT_EQ(load::count(m), 0);
  for (auto k : m.force_kernels) EXPECT_NE(k, &load::forces);
}

}  // namespace
}  // namespace nf
