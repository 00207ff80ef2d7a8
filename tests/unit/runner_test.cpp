// The procedure runner: what it does on its own initiative during the phases.
#include "procedures/runner.h"
#include "io/run_file.h"
#include "measures/channel_filter.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/run_folder.h"
#include "model/builder.h"
#include "scene/reader.h"
#include "scene_snippets.h"

namespace nf {
namespace {

Model build(const std::string& text) { return build_model(SceneDoc::parse(text, "runner.toml")); }

// A sphere launched past a short cable (nothing in its way) along -y, then a hold: the
// hold (undamped: the ledger then closes to round-off) takes the block out once it is
// beyond every node, books its energy as external, reports it as passed through, and says so.
// --force clears what netfall wrote (its files, its frame images) and nothing else.
TEST(Runner, ForceRemovesOnlyWhatNetfallWrote) {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / ("nf_force_" + std::to_string(::getpid()));
  fs::remove_all(d);
  for (const char* sub : {"frames", "key_frames", "notes"}) fs::create_directories(d / sub);
  for (const char* f : {"run.h5", "summary.json", "dossier.pdf", "my_scene.toml"}) std::ofstream(d / f) << "x";
  for (const char* f : {"frames/frame_00000.png", "frames/frame_12345.png", "frames/my_photo.png",
                        "key_frames/frame_00007.png", "notes/frame_00001.png", "frames/frame_1.png"})
    std::ofstream(d / f) << "x";
  EXPECT_THROW(nf::prepare_run_folder(d.string(), false), std::runtime_error);  // not empty, no --force
  nf::prepare_run_folder(d.string(), true);
  for (const char* gone :
       {"run.h5", "summary.json", "dossier.pdf", "frames/frame_00000.png", "frames/frame_12345.png", "key_frames"})
    EXPECT_FALSE(fs::exists(d / gone)) << gone;
  for (const char* kept : {"my_scene.toml", "frames/my_photo.png", "notes/frame_00001.png", "frames/frame_1.png"})
    EXPECT_TRUE(fs::exists(d / kept)) << kept;
  EXPECT_TRUE(nf::is_frame_image("frame_00042.png"));
  EXPECT_FALSE(nf::is_frame_image("frame_42.png"));
  EXPECT_FALSE(nf::is_frame_image("frame_0004a.png"));
  fs::remove_all(d);
}

TEST(Runner, BlockThroughTheNetIsTakenOutOfTheHold) {
  const Model m = build(R"(
[solver]
dt = 1e-4
gravity = [0.0, -9.81, 0.0]
)" + test::anchored_cable("[0.0, 0.0, 0.0]", "[2.0, 0.0, 0.0]", 4, 0.012) +
                        test::sphere_boulder("block", 0.2, 100.0, "[1.0, 20.0, 3.0]") +
                        test::impact_phase("impact", "block", "[1.0, 0.0, 3.0]", "[0.0, -1.0, 0.0]", 20.0, 0.05) + R"(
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
  for (const auto& w : r.summary["warnings"])
    said = said || w.get<std::string>().find("went through the net") != std::string::npos;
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
)" +
                        test::impact_phase("pull", "block", "[0.0, 0.0, 0.0]", "[0.0, 0.0, -1.0]", 0.05, 4.0,
                                           "gap = 0.001\ndriven = true\n"));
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
  // The driver's work went into elastic energy (quasi-static: the node barely moves): the
  // string's closed form, and the rest the contact's (its line penalty on the two segments
  // about the node, 6 % here).
  const auto& e = r.summary["energy"];
  const double work = e["external_J"].get<double>() - 0.5 * 50 * 0.05 * 0.05;  // launch KE out
  const double string = 2 * 0.5 * ea / half * (len - half) * (len - half);
  EXPECT_NEAR(work, e["elastic_J"].get<double>(), 0.005 * work);
  EXPECT_NEAR(string, work - r.state.contact_elastic, 0.005 * work);
  EXPECT_GT(string, 0.9 * work);
  EXPECT_LT(std::abs(r.summary["energy"]["balance_error_rel"].get<double>()), 1e-3);
}

// A 100 kg sphere dropped between two parallel strings, then a hold (kinetic damping, no
// contact friction: one equilibrium). At the relaxation's own step, with the sphere on
// fictitious inertia once the strings have stopped it, it comes to the same rest as plain
// kinetic damping at the scene's step with its own mass, in a fraction of the steps; the
// anchors then carry the whole weight, and the sphere leaves the phase at rest on its own
// inertia again.
TEST(Runner, BoulderRelaxesOnFictitiousInertiaToTheSameRest) {
  auto scene = [](const char* ratio) {
    std::string t = R"(
[solver]
dt = 1e-5
gravity = [0.0, -9.81, 0.0]
[contact]
friction = 0.0
)";
    for (const char* z : {"-0.1", "0.1"}) {
      const std::string c = std::string("c") + (z[0] == '-' ? "n" : "p");
      t += test::anchored_cable_named(c, c + ".a", c + ".b", std::string("[-1.0, 0.0, ") + z + "]",
                                      std::string("[1.0, 0.0, ") + z + "]", 8, 0.012);
    }
    t += test::sphere_boulder("block", 0.2, 100.0, "[0.0, 5.0, 0.0]");
    t += test::impact_phase("drop", "block", "[0.0, 0.0, 0.0]", "[0.0, -1.0, 0.0]", 0.2, 0.05, "gap = 0.01\n");
    t += R"(
[[phase]]
name = "hold"
type = "equilibrium"
duration = 10.0
kinetic_damping = true
residual_tol = 1e-4
step_ratio = )" +
         std::string(ratio) + "\n";
    return t;
  };
  const RunResult own = run(build(scene("0.7")), RunOptions{});
  const Model mp = build(scene("0"));
  const RunResult plain = run(mp, RunOptions{});
  ASSERT_TRUE(own.completed) << own.message;
  ASSERT_TRUE(plain.completed) << plain.message;
  const auto& ho = own.summary["phases"][1];
  const auto& hp = plain.summary["phases"][1];
  const int64_t n_own = ho["steps"].get<int64_t>(), n_plain = hp["steps"].get<int64_t>();
  std::printf(
      "[runner] sphere on strings, hold: own step %lld steps (dt %.3g..%.3g s, %.3f s), plain %lld steps "
      "(%.3f s); rest y %.7f / %.7f m; balance %.2e / %.2e\n",
      static_cast<long long>(n_own), ho["dt_s"].get<double>(), ho["dt_max_s"].get<double>(),
      ho["t_end"].get<double>() - ho["t_start"].get<double>(), static_cast<long long>(n_plain),
      hp["t_end"].get<double>() - hp["t_start"].get<double>(), own.state.bx[0].y(), plain.state.bx[0].y(),
      own.summary["energy"]["balance_error_rel"].get<double>(),
      plain.summary["energy"]["balance_error_rel"].get<double>());
  for (const auto* h : {&ho, &hp}) {
    EXPECT_LT((*h)["residual_rel"].get<double>(), 1e-4);  // ended on its residual
    EXPECT_LT((*h)["t_end"].get<double>() - (*h)["t_start"].get<double>(), 9.99);
  }
  EXPECT_LT(n_own, n_plain / 3);
  EXPECT_NEAR(own.state.bx[0].y(), plain.state.bx[0].y(), 1e-5);
  EXPECT_NEAR(own.state.bx[0].x(), plain.state.bx[0].x(), 1e-5);
  EXPECT_NEAR(own.state.bx[0].z(), plain.state.bx[0].z(), 1e-5);
  // The anchors hold the sphere and the strings' nodes, to the residual: at most 1e-4 of
  // the sphere's weight out of balance on the sphere and on each free node.
  double weight = 100.0 * 9.81;
  int free_nodes = 0;
  for (int i = 0; i < mp.nodes.size(); ++i) weight += mp.nodes.mass[i] * 9.81, free_nodes += own.state.inv_mass[i] > 0;
  Vec3 held = Vec3::Zero();
  for (const Vec3& r : own.state.reaction) held += r;
  EXPECT_NEAR(held.y(), weight, (free_nodes + 1) * 1e-4 * 100.0 * 9.81);
  EXPECT_EQ(own.state.inertia_scale[0], 1.0);
  EXPECT_EQ(own.state.bv[0], Vec3::Zero());
  for (const RunResult* r : {&own, &plain})
    EXPECT_LT(std::abs(r->summary["energy"]["balance_error_rel"].get<double>()), 1e-4);
}

// [solver] perturbation moves every free node's start by a fixed pseudo-random amount of
// at most that much per coordinate, the same at every make_state; anchored nodes stay.
TEST(Runner, PerturbationMovesFreeNodesOnly) {
  const std::string text = R"([solver]
dt = 1e-5
gravity = [0.0, 0.0, -9.81]
)" + test::anchored_cable("[0.0, 0.0, 0.0]", "[2.0, 0.0, 0.0]", 8, 0.012) +
                           R"(
[[phase]]
name = "p"
type = "equilibrium"
duration = 0.1
)";
  auto with = [&](const std::string& line) {  // the scene with a line added to [solver]
    std::string t = text;
    return t.insert(t.find("dt = 1e-5\n"), line + "\n");
  };
  const Model m0 = build(text);
  const Model m1 = build(with("perturbation = 1e-6"));
  EXPECT_EQ(m1.perturbation, 1e-6);
  const State s0 = make_state(m0), s1 = make_state(m1), s1b = make_state(m1);
  int free = 0, shifted = 0;
  for (int i = 0; i < m0.nodes.size(); ++i) {
    const Vec3 d = s1.x[i] - s0.x[i];
    EXPECT_EQ(s1.x[i], s1b.x[i]) << m0.nodes.name[i];  // deterministic
    if (s1.inv_mass[i] == 0) {
      EXPECT_EQ(d.norm(), 0.0) << m0.nodes.name[i];
      continue;
    }
    ++free;
    EXPECT_LE(d.cwiseAbs().maxCoeff(), 1e-6) << m0.nodes.name[i];
    shifted += d.cwiseAbs().minCoeff() > 1e-9;
  }
  EXPECT_GT(free, 4);
  EXPECT_EQ(shifted, free);  // every coordinate of every free node moved
  // Out of range: a clear message naming the key.
  try {
    build(with("perturbation = -1.0"));
    ADD_FAILURE() << "a negative perturbation was accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("perturbation"), std::string::npos) << e.what();
  }
}

// An impact's sensors report their CFC 60 peak (as laboratories filter forces, SAE J211-1)
// beside the raw one: the filter applied to run.h5's samples of the phase gives it; a
// relaxation (no time history) reports none.
TEST(Runner, ImpactSensorsReportTheirFilteredPeak) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("nf_cfc_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const Model m = load_model(std::string(NETFALL_SOURCE_DIR) + "/templates/scenes/barrier_small.toml", {});
  prepare_run_folder(dir.string(), false);
  RunOptions opt;
  opt.out_dir = dir.string();
  const RunResult r = run(m, opt);
  ASSERT_TRUE(r.completed) << r.message;
  const auto& eq = r.summary["phases"][0];
  const auto& imp = r.summary["phases"][1];
  EXPECT_FALSE(eq.contains("sensor_filter"));
  EXPECT_FALSE(eq["sensors"].begin().value().contains("max_filtered_N"));
  EXPECT_EQ(imp["sensor_filter"], "CFC 60");
  const RunReader rr((dir / "run.h5").string());
  const std::vector<double> t = rr.sensor_times();
  const double t0 = imp["t_start"].get<double>(), t1 = imp["t_end"].get<double>();
  for (int k = 0; k < rr.n_sensors(); ++k) {
    const std::vector<double> all = rr.sensor_series(k);
    std::vector<double> phase;
    for (size_t i = 0; i < t.size(); ++i)
      if (t[i] > t0 && t[i] <= t1 + 1e-12) phase.push_back(all[i]);
    ASSERT_GT(phase.size(), 100u);
    double peak = 0;
    for (double x : measures::cfc_filter(phase, 1 / m.output.force_rate, 60)) peak = std::max(peak, x);
    const auto& sj = imp["sensors"][rr.sensor_names()[k]];
    EXPECT_NEAR(sj["max_filtered_N"].get<double>(), peak, 1e-9 * peak) << rr.sensor_names()[k];
    EXPECT_GT(sj["max_filtered_N"].get<double>(), 0);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace nf
