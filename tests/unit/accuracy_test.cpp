// The accuracy study: the default sweep, the errors and the Pareto front against a hand
// computation, the results it reads from a summary, and `netfall study accuracy` end to
// end on the small barrier (table, JSON and chart written; bad input refused cleanly).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io/json_file.h"
#include "studies/accuracy.h"

namespace {

namespace fs = std::filesystem;
using nf::study::Outcome;

bool has_set(const nf::study::Setting& s, const std::string& prefix, double v) {
  for (const std::string& x : s.sets)
    if (x.rfind(prefix, 0) == 0 && std::abs(std::stod(x.substr(prefix.size())) - v) <= 1e-9 * v) return true;
  return false;
}

TEST(AccuracyStudy, DefaultSweepRunsFromATenthOfTheStepToTheCriticalOne) {
  const double dt = 1e-5, crit = 3.9e-5;
  const auto v = nf::study::default_settings(dt, crit, true, true);
  ASSERT_GE(v.size(), 10u);
  EXPECT_EQ(v[0].group, "dt");
  EXPECT_TRUE(has_set(v[0], "solver.dt=", dt / 10)) << "the reference is a tenth of the scene's step";
  int steps = 0, scaled = 0, sliding = 0, rings = 0, roundoff = 0;
  for (const auto& s : v) {
    if (s.group == "dt") {
      ++steps;
      for (const std::string& x : s.sets)  // never above 0.9 of the estimate
        if (x.rfind("solver.dt=", 0) == 0) {
          EXPECT_LE(std::stod(x.substr(10)), 0.9 * crit * (1 + 1e-9)) << x;
        }
    }
    if (s.group == "mass scaling") {
      ++scaled;
      EXPECT_TRUE(has_set(s, "solver.mass_scaling_dt=", 1.5 * crit) || has_set(s, "solver.mass_scaling_dt=", 2 * crit));
    }
    sliding += s.group == "sliding solver";
    rings += s.group == "ring law";
    if (s.group == "round-off") {  // the scene's step, nodes moved at round-off scale
      ++roundoff;
      EXPECT_TRUE(has_set(s, "solver.perturbation=", 1e-12));
      for (const std::string& x : s.sets) EXPECT_NE(x.rfind("solver.dt=", 0), 0u) << x;
    }
  }
  EXPECT_GE(steps, 6);  // dt/10, dt/4, dt/2, dt, 2 dt, 3 dt, 0.9 dt_crit
  EXPECT_EQ(scaled, 2);
  EXPECT_EQ(sliding, 2);
  EXPECT_EQ(rings, 1);
  EXPECT_EQ(roundoff, 1);
  // A scene without sliding cables or plasticity gets no setting for them.
  for (const auto& s : nf::study::default_settings(dt, crit, false, false))
    EXPECT_TRUE(s.group == "dt" || s.group == "mass scaling" || s.group == "round-off") << s.group;
}

Outcome row(const std::string& label, double wall, double elong, double height, double s1, double s2, double d1,
            const std::string& status = "completed") {
  Outcome o;
  o.setting = {"dt", label, {}};
  o.status = status;
  o.wall_s = wall;
  o.values = {
      {"elongation_m", elong}, {"residual_height_m", height}, {"sensor:S1", s1}, {"sensor:S2", s2}, {"device:D1", d1}};
  return o;
}

TEST(AccuracyStudy, ErrorsAndParetoFrontMatchAHandComputation) {
  std::vector<Outcome> rows = {row("ref", 10, 1.0, 2.0, 100, 50, 0.5), row("A", 1, 1.1, 2.0, 90, 50, 0.5),
                               row("B", 2, 1.05, 2.0, 100, 52, 0.5), row("C", 3, 1.2, 2.1, 100, 50, 0.4),
                               row("D", 0.5, 1.0, 2.0, 100, 50, 0.5, "unstable")};
  rows[0].reference = true;
  // A sensor under a tenth of the largest reference peak is noise: A's tenfold S3 counts not.
  rows[0].values["sensor:S3"] = 5;
  for (size_t i = 1; i < rows.size(); ++i) rows[i].values["sensor:S3"] = i == 1 ? 50 : 5;
  nf::study::compare(rows);
  EXPECT_DOUBLE_EQ(rows[0].err_max, 0);
  EXPECT_NEAR(rows[1].err_elongation, 0.1, 1e-12);
  EXPECT_NEAR(rows[1].err_sensors, 10.0 / 100, 1e-12);  // S1 against its own peak; S3 ignored
  EXPECT_NEAR(rows[1].err_max, 0.1, 1e-12);
  EXPECT_NEAR(rows[2].err_sensors, 2.0 / 50, 1e-12);
  EXPECT_NEAR(rows[2].err_max, 0.05, 1e-12);
  EXPECT_NEAR(rows[3].err_height, 0.05, 1e-12);
  EXPECT_NEAR(rows[3].err_devices, 0.1 / 0.5, 1e-12);
  EXPECT_NEAR(rows[3].err_max, 0.2, 1e-12);
  EXPECT_TRUE(std::isnan(rows[4].err_max));  // did not complete: no error, not on the front
  EXPECT_TRUE(rows[0].pareto);               // the most accurate
  EXPECT_TRUE(rows[1].pareto);               // the fastest that completed
  EXPECT_TRUE(rows[2].pareto);               // between them
  EXPECT_FALSE(rows[3].pareto);              // slower and less accurate than A and B
  EXPECT_FALSE(rows[4].pareto);
  // The table read back gives the same errors and front.
  const auto back = nf::study::from_json(nf::study::to_json(rows));
  ASSERT_EQ(back.size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(back[i].pareto, rows[i].pareto);
    EXPECT_TRUE(back[i].err_max == rows[i].err_max || (std::isnan(back[i].err_max) && std::isnan(rows[i].err_max)));
  }
  // The CSV: a header and one line per setting; the column after "reference" marks the front.
  const std::string csv = nf::study::to_csv(rows);
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("group,label,overrides,status,", 0), 0u) << line;
  int lines = 0;
  while (std::getline(in, line)) {
    // group,label,overrides are quoted without commas here: field 16 (0-based) is pareto.
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    ASSERT_GT(f.size(), 16u) << line;
    EXPECT_EQ(f[16], rows[lines].pareto ? "1" : "0") << line;
    EXPECT_EQ(f[15], rows[lines].reference ? "1" : "0") << line;
    ++lines;
  }
  EXPECT_EQ(lines, 5);
  EXPECT_NE(csv.find("sensor:S1"), std::string::npos);
}

// Replicate runs give each setting the band of its largest error, its first run included;
// a replicate that did not complete leaves no band.
TEST(AccuracyStudy, ReplicatesGiveTheBandOfTheLargestError) {
  std::vector<Outcome> rows = {row("ref", 10, 1.0, 2.0, 100, 50, 0.5), row("A", 1, 1.1, 2.0, 100, 50, 0.5),
                               row("B", 2, 1.0, 2.0, 100, 50, 0.5)};
  rows[0].reference = true;
  rows[1].replicates = {row("", 0, 1.02, 2.0, 100, 50, 0.5).values, row("", 0, 1.0, 2.0, 100, 56, 0.5).values};
  rows[2].replicates = {std::map<std::string, double>{}};
  nf::study::compare(rows);
  EXPECT_NEAR(rows[1].err_max, 0.1, 1e-12);      // still the first run's
  EXPECT_NEAR(rows[1].err_max_lo, 0.02, 1e-12);  // elongation 2 %
  EXPECT_NEAR(rows[1].err_max_hi, 0.12, 1e-12);  // S2 12 %
  EXPECT_TRUE(std::isnan(rows[2].err_max_lo));
  EXPECT_TRUE(std::isnan(rows[0].err_max_lo));  // no replicates
  const auto back = nf::study::from_json(nf::study::to_json(rows));
  EXPECT_NEAR(back[1].err_max_hi, 0.12, 1e-12);
}

TEST(AccuracyStudy, ResultsAreReadFromTheFirstImpactOn) {
  const nlohmann::json s = nlohmann::json::parse(R"({"phases": [
    {"type": "equilibrium", "max_deflection_m": 0.2, "residual_height_m": 2.5,
     "sensors": {"S1": {"max_tension_N": 9000}}, "devices": {"D1": 0.0}},
    {"type": "impact", "max_deflection_m": 1.5, "residual_height_m": 1.9,
     "sensors": {"S1": {"max_tension_N": 5000, "max_filtered_N": 4200}}, "devices": {"D1": 0.3}},
    {"type": "equilibrium", "max_deflection_m": 1.2, "residual_height_m": 2.0,
     "sensors": {"S1": {"max_tension_N": 6000}}, "devices": {"D1": 0.31}}]})");
  const auto r = nf::study::results_of(s);
  EXPECT_DOUBLE_EQ(r.at("elongation_m"), 1.5);       // the largest after the launch
  EXPECT_DOUBLE_EQ(r.at("residual_height_m"), 2.0);  // the last one
  EXPECT_DOUBLE_EQ(r.at("sensor:S1"), 4200);         // the filtered peak (a relaxation has none)
  EXPECT_DOUBLE_EQ(r.at("sensor_raw:S1"), 6000);     // the settling transient (9 kN) is not a result
  EXPECT_DOUBLE_EQ(r.at("device:D1"), 0.31);         // cumulative: the last phase's
}

int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(AccuracyStudy, CommandWritesTheTableTheJsonAndTheChart) {
  const fs::path dir = fs::temp_directory_path() / "netfall_accuracy_test";
  fs::remove_all(dir);
  const std::string base = std::string(NETFALL_BIN) + " study accuracy " + NETFALL_SOURCE_DIR +
                           "/templates/scenes/barrier_small.toml --quiet --set phase.0.duration=0.3 "
                           "--set phase.1.duration=0.04 --only 'sliding solver' --replicates 2 --out " +
                           dir.string();
  ASSERT_EQ(sh(base + " > " + (dir.string() + ".out")), 0);
  // The reference and the two sliding tolerances.
  std::ifstream csv(dir / "accuracy.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 4);
  const nlohmann::json j = nf::read_json((dir / "accuracy.json").string());
  ASSERT_EQ(j["settings"].size(), 3u);
  EXPECT_TRUE(j["settings"][0]["reference"].get<bool>());
  EXPECT_EQ(j["settings"][0]["errors"]["max"].get<double>(), 0.0);
  for (const auto& s : j["settings"]) {
    EXPECT_EQ(s["status"], "completed") << s.dump();
    EXPECT_EQ(s["replicates"].size(), 1u) << s.dump();  // --replicates 2: one more run each
    EXPECT_TRUE(s["errors"]["max_band"][1].is_number()) << s.dump();
    EXPECT_TRUE(s["errors"]["elongation"].is_number()) << s.dump();
    EXPECT_GT(s["values"]["elongation_m"].get<double>(), 0.05);  // the block got into the net
  }
  // The chart is a real PNG of the size it draws.
  std::ifstream png(dir / "accuracy.png", std::ios::binary);
  char sig[8] = {};
  png.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  EXPECT_GT(fs::file_size(dir / "accuracy.png"), 20000u);
  // An existing folder is refused without --force; an invalid override creates nothing.
  EXPECT_NE(sh(base + " > /dev/null 2>&1"), 0);
  const fs::path bad = dir.string() + "_bad";
  fs::remove_all(bad);
  EXPECT_EQ(sh(std::string(NETFALL_BIN) + " study accuracy " + NETFALL_SOURCE_DIR +
               "/templates/scenes/barrier_small.toml --set solver.dt=-1 --out " + bad.string() + " 2> " +
               (bad.string() + ".err")),
            1);
  EXPECT_FALSE(fs::exists(bad));
  std::ifstream err(bad.string() + ".err");
  const std::string msg((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(msg.find("solver.dt"), std::string::npos) << msg;
  fs::remove_all(dir);
  fs::remove(dir.string() + ".out");
  fs::remove(bad.string() + ".err");
}

}  // namespace
