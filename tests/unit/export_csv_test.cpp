// netfall export --csv: tidy files whose every value reads back to run.h5's, units in the
// headers, names quoted as CSV needs, and a run --force that removes an old export.
#include "io/export_csv.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/run_file.h"
#include "io/run_schema.h"
#include "model/builder.h"
#include "procedures/runner.h"

namespace nf {
namespace {

namespace fs = std::filesystem;

// The rows of a CSV file, split at commas outside quotes (RFC 4180).
std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> row(1);
    bool quoted = false;
    for (size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        row.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = !quoted;
      } else if (c == ',' && !quoted) {
        row.emplace_back();
      } else {
        row.back() += c;
      }
    }
    rows.push_back(row);
  }
  return rows;
}

class ExportCsv : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("nf_export_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    // A short barrier run, with a sensor whose name needs quoting.
    Model m = load_model(std::string(NETFALL_SOURCE_DIR) + "/templates/scenes/barrier_small.toml",
                         {"phase.0.duration=0.05", "phase.1.duration=0.05", "sensor.0.name=\"S1, \\\"top\\\"\""});
    prepare_run_folder(dir_.string(), false);
    RunOptions opt;
    opt.out_dir = dir_.string();
    ASSERT_TRUE(run(m, opt).completed);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(ExportCsv, EveryValueReadsBackToTheRunFile) {
  const fs::path out = dir_ / "export";
  const auto files = export_csv((dir_ / "run.h5").string(), out.string());
  EXPECT_EQ(files.size(), 5u);
  const RunReader r((dir_ / "run.h5").string());

  const auto sensors = read_csv(out / "sensors.csv");
  ASSERT_EQ(sensors[0], (std::vector<std::string>{"time [s]", "sensor", "kind", "value [N]"}));
  ASSERT_EQ(sensors.size(), 1u + r.n_sensor_samples() * r.n_sensors());
  EXPECT_EQ(sensors[1][1], "S1, \"top\"");  // quoted and unquoted back
  const std::vector<double> t = r.sensor_times(), v1 = r.sensor_series(1);
  const size_t i = r.n_sensor_samples() - 1, row = 1 + i * r.n_sensors() + 1;
  EXPECT_EQ(std::stod(sensors[row][0]), t[i]);
  EXPECT_EQ(std::stod(sensors[row][3]), v1[i]);
  EXPECT_EQ(sensors[row][2], r.sensor_strings("kinds")[1]);

  const auto devices = read_csv(out / "devices.csv");
  const auto names = r.strings(h5::kTopologyDissipatorNames);
  ASSERT_FALSE(names.empty());
  ASSERT_EQ(devices.size(), 1u + r.n_frames() * names.size());
  const std::vector<double> e = r.doubles(h5::kFramesDissipatorElongation);
  EXPECT_EQ(devices.back()[1], names.back());
  EXPECT_EQ(std::stod(devices.back()[2]), e.back());

  const auto anchors = read_csv(out / "anchors.csv");
  ASSERT_EQ(anchors[0].back(), "|F| [N]");
  const std::vector<double> f = r.doubles(h5::kFramesAnchorReaction);
  const double* last = f.data() + f.size() - 3;
  EXPECT_EQ(std::stod(anchors.back()[2]), last[0]);
  EXPECT_NEAR(std::stod(anchors.back()[5]), std::sqrt(last[0] * last[0] + last[1] * last[1] + last[2] * last[2]),
              1e-12 * (1 + std::abs(last[2])));

  const auto energy = read_csv(out / "energy.csv");
  ASSERT_EQ(energy.size(), 1u + r.n_frames());
  EXPECT_EQ(energy[0][2], "kinetic [J]");
  EXPECT_EQ(energy[0][8], "brakes [J]");
  const std::vector<double> led = r.doubles(h5::kFramesEnergy);
  EXPECT_EQ(std::stod(energy.back()[8]), led[led.size() - 10 + 6]);
  EXPECT_EQ(energy.back()[1], "impact");

  const auto phases = read_csv(out / "phases.csv");
  ASSERT_EQ(phases.size(), 3u);
  EXPECT_EQ(phases[2][0], "impact");
  EXPECT_EQ(std::stod(phases[2][3]), r.phases()[1].t_end);
}

TEST_F(ExportCsv, RunForceRemovesAnOldExportOnly) {
  const fs::path out = dir_ / "export";
  export_csv((dir_ / "run.h5").string(), out.string());
  fs::create_directories(out / "vtk");
  std::ofstream(out / "vtk" / "frame_00003.vtp") << "old";
  std::ofstream(out / "my_notes.txt") << "mine";
  prepare_run_folder(dir_.string(), true);
  EXPECT_FALSE(fs::exists(out / "sensors.csv"));
  EXPECT_FALSE(fs::exists(out / "vtk"));
  EXPECT_TRUE(fs::exists(out / "my_notes.txt"));
}

}  // namespace
}  // namespace nf
