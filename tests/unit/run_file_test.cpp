// run.h5 / run.xdmf / summary.json I/O: exact round trips, empty kinds, clear errors on bad
// files, and a writer killed with SIGKILL still leaving its frames readable (SWMR).
#include "io/run_file.h"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "components/registry.h"
#include <sstream>

#include "io/json_file.h"
#include "io/xdmf.h"
#include "model/builder.h"
#include "procedures/runner.h"

namespace nf {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test, removed afterwards.
class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("nf_io_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// 4 nodes on a line, 3 bars in one cable, 2 anchors, a sphere and a tetrahedron, 2 sensors.
Model small_model() {
  Model m;
  m.scene_path = "templates/scenes/small.toml";
  m.scene_text = "[scene]\nname = \"small\"\n# unicode: \xc3\xa9\n";
  m.dt = 2e-5;
  m.output.frame_rate = 500;
  m.output.force_rate = 10000;
  for (int i = 0; i < 4; ++i) {
    m.nodes.mass.push_back(1.5 + i);
    m.nodes.x0.push_back(Vec3(i, 0, 0));
    m.nodes.name.push_back("cable[" + std::to_string(i) + "]");
  }
  for (int i = 0; i < 3; ++i) {
    m.bars.n0.push_back(i);
    m.bars.n1.push_back(i + 1);
    m.bars.rest_len.push_back(0.999 + 1e-4 * i);
    m.bars.ea.push_back(1e7);
    m.bars.cable.push_back(0);
  }
  CableInfo c;
  c.name = "top_rope";
  c.n_bars = 3;
  c.nodes = {0, 1, 2, 3};
  m.cables.push_back(c);
  m.anchors.node = {0, 3};
  m.anchors.release_force = {kInf, 5e4};
  m.anchors.name = {"left", "right"};

  Shape sphere;
  sphere.kind = Shape::kSphere;
  sphere.radius = 0.4;
  Shape tet;
  tet.kind = Shape::kPolyhedron;
  tet.radius = 0;
  tet.vertex = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  tet.face = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (const Shape* s : {&sphere, &tet}) {
    m.bodies.mass.push_back(s == &sphere ? 320.0 : 800.0);
    m.bodies.shape.push_back(*s);
  }
  m.bodies.name = {"boulder", "block"};
  m.sensors.kind = {kind_index("cable"), kind_index("anchor")};
  m.sensors.index = {1, 0};
  m.sensors.name = {"mid_bar", "left_anchor"};
  m.sensors.target = {"cable 'c', segment 1", "anchor 'left'"};
  return m;
}

// make_state lives elsewhere: size the State by hand.
State sized_state(const Model& m) {
  State s;
  s.x.assign(m.nodes.size(), Vec3::Zero());
  s.v.assign(m.nodes.size(), Vec3::Zero());
  s.tension.assign(m.bars.size(), 0.0);
  s.bx.assign(m.bodies.size(), Vec3::Zero());
  s.bq.assign(m.bodies.size(), Quat::Identity());
  return s;
}

// Deterministic contents of frame k, so any process can predict what was written.
void fill_frame(State& s, int k) {
  s.t = 2e-3 * k;  // [s]
  s.phase = k / 10;
  for (size_t i = 0; i < s.x.size(); ++i) s.x[i] = Vec3(i + 0.1 * k, -0.5 * i + 1e-3 * k, 0.25 * k + 1.0 / 3.0);
  for (size_t i = 0; i < s.tension.size(); ++i) s.tension[i] = 1000.1 * i + k / 7.0;
  for (size_t i = 0; i < s.bx.size(); ++i) {
    s.bx[i] = Vec3(0.01 * k, i, 5.0 - 0.001 * k * k);
    s.bq[i] = Quat(Eigen::AngleAxisd(0.1 * k + i, Vec3(1, 2, 3).normalized()));
  }
}

double sensor_value(int row, int sensor) { return 17.0 * sensor + std::sin(1e-3 * row); }

TEST_F(IoTest, RoundTripIsExact) {
  const Model m = small_model();
  const std::string path = file("run.h5");
  const int nf = 37, ns = 1000;  // sensor rows span several 256-row blocks and a remainder
  {
    RunWriter w(path, m, "0.1.0", "abc123def456");
    State s = sized_state(m);
    int row = 0;
    for (int k = 0; k < nf; ++k) {
      fill_frame(s, k);
      for (; row < (k + 1) * ns / nf; ++row) {
        double v[2] = {sensor_value(row, 0), sensor_value(row, 1)};
        w.append_sensors(1e-4 * row, v);
      }
      w.append_frame(s);
    }
    EXPECT_EQ(w.n_frames(), nf);
    w.close();
    w.close();  // idempotent
  }

  RunReader r(path);
  EXPECT_EQ(r.attr("scene_text"), m.scene_text);
  EXPECT_EQ(r.attr("scene_path"), m.scene_path);
  EXPECT_EQ(r.attr("program_version"), "0.1.0");
  EXPECT_EQ(r.attr("source_revision"), "abc123def456");
  EXPECT_EQ(r.attr_double("dt"), 2e-5);
  EXPECT_EQ(r.attr_double("frame_rate"), 500.0);
  EXPECT_EQ(r.attr_double("force_rate"), 10000.0);
  EXPECT_TRUE(r.has_attr("format_version"));
  EXPECT_FALSE(r.has_attr("no_such_attr"));
  EXPECT_THROW(r.attr("no_such_attr"), std::runtime_error);

  ASSERT_EQ(r.n_frames(), nf);
  ASSERT_EQ(r.n_nodes(), 4);
  ASSERT_EQ(r.n_bars(), 3);
  ASSERT_EQ(r.n_bodies(), 2);
  ASSERT_EQ(r.n_sensors(), 2);

  EXPECT_EQ(r.node_names(), m.nodes.name);
  EXPECT_EQ(r.node_mass(), m.nodes.mass);
  auto bn = r.bar_nodes();
  ASSERT_EQ(bn.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(bn[i][0], m.bars.n0[i]);
    EXPECT_EQ(bn[i][1], m.bars.n1[i]);
  }
  EXPECT_EQ(r.bar_rest_length(), m.bars.rest_len);
  EXPECT_EQ(r.bar_cable(), m.bars.cable);
  EXPECT_EQ(r.cable_names(), std::vector<std::string>{"top_rope"});
  EXPECT_EQ(r.anchor_nodes(), m.anchors.node);
  EXPECT_EQ(r.anchor_names(), m.anchors.name);
  EXPECT_EQ(r.sensor_names(), m.sensors.name);
  EXPECT_EQ(r.sensor_strings("kinds"), (std::vector<std::string>{"cable", "anchor"}));
  EXPECT_EQ(r.sensor_strings("targets"), m.sensors.target);
  EXPECT_EQ(r.sensor_strings("quantities"), (std::vector<std::string>{"cable tension", "anchor reaction (magnitude)"}));

  auto shapes = r.body_shapes();
  ASSERT_EQ(shapes.size(), 2u);
  EXPECT_EQ(shapes[0].name, "boulder");
  EXPECT_EQ(shapes[0].kind, "sphere");
  EXPECT_EQ(shapes[0].radius, 0.4);
  EXPECT_EQ(shapes[0].mass, 320.0);
  EXPECT_TRUE(shapes[0].vertices.empty());
  EXPECT_TRUE(shapes[0].faces.empty());
  EXPECT_EQ(shapes[1].kind, "polyhedron");
  EXPECT_EQ(shapes[1].vertices, m.bodies.shape[1].vertex);
  EXPECT_EQ(shapes[1].faces, m.bodies.shape[1].face);

  State s = sized_state(m);
  std::vector<Vec3> buf;
  std::vector<float> tbuf;
  for (int k = 0; k < nf; ++k) {
    fill_frame(s, k);
    EXPECT_EQ(r.frame_time(k), s.t);
    EXPECT_EQ(r.frame_phase(k), s.phase);
    EXPECT_EQ(r.positions(k), s.x);
    r.positions(k, buf);
    EXPECT_EQ(buf, s.x);
    r.bar_tension(k, tbuf);
    ASSERT_EQ(tbuf.size(), 3u);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(tbuf[i], static_cast<float>(s.tension[i]));
    EXPECT_EQ(r.bar_tension(k), tbuf);
    EXPECT_EQ(r.body_position(k), s.bx);
    auto q = r.body_orientation(k);
    ASSERT_EQ(q.size(), 2u);
    for (int i = 0; i < 2; ++i) EXPECT_EQ(q[i].coeffs(), s.bq[i].coeffs());
  }
  EXPECT_EQ(r.frame_times().size(), static_cast<size_t>(nf));
  EXPECT_THROW(r.positions(nf), std::out_of_range);
  EXPECT_THROW(r.frame_time(-1), std::out_of_range);

  ASSERT_EQ(r.n_sensor_samples(), ns);
  auto st = r.sensor_times();
  auto s0 = r.sensor_series(0), s1 = r.sensor_series(1);
  ASSERT_EQ(st.size(), static_cast<size_t>(ns));
  for (int i = 0; i < ns; ++i) {
    EXPECT_EQ(st[i], 1e-4 * i);
    EXPECT_EQ(s0[i], sensor_value(i, 0));
    EXPECT_EQ(s1[i], sensor_value(i, 1));
  }
  EXPECT_THROW(r.sensor_series(2), std::out_of_range);

  EXPECT_EQ(r.dataset_shape("/frames/positions"), (std::vector<int64_t>{nf, 4, 3}));
  EXPECT_EQ(r.dataset_shape("/frames/body_orientation"), (std::vector<int64_t>{nf, 2, 4}));
  EXPECT_EQ(r.dataset_shape("/sensors/values"), (std::vector<int64_t>{ns, 2}));
}

TEST_F(IoTest, SensorsWithoutFramesAreWrittenOnClose) {
  const Model m = small_model();
  const std::string path = file("run.h5");
  {
    RunWriter w(path, m, "v", "r");
    for (int i = 0; i < 300; ++i) {  // one full block plus a partial one
      double v[2] = {1.0 * i, -1.0 * i};
      w.append_sensors(i * 1e-4, v);
    }
  }  // destructor closes
  RunReader r(path);
  EXPECT_EQ(r.n_frames(), 0);
  ASSERT_EQ(r.n_sensor_samples(), 300);
  EXPECT_EQ(r.sensor_series(1)[299], -299.0);
}

TEST_F(IoTest, WrongStateSizeIsAnError) {
  const Model m = small_model();
  RunWriter w(file("run.h5"), m, "v", "r");
  State s = sized_state(m);
  s.tension.pop_back();
  try {
    w.append_frame(s);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("tension"), std::string::npos) << e.what();
  }
  w.close();
  EXPECT_THROW(w.append_frame(sized_state(m)), std::runtime_error);
}

TEST_F(IoTest, ModelWithoutBarsBodiesOrSensors) {
  Model m;
  m.nodes.mass = {1.0, 2.0};
  m.nodes.x0 = {Vec3::Zero(), Vec3::UnitX()};
  m.nodes.name = {"a", "b"};
  const std::string path = file("run.h5");
  {
    RunWriter w(path, m, "v", "r");
    State s = sized_state(m);
    for (int k = 0; k < 5; ++k) {
      fill_frame(s, k);
      w.append_sensors(k * 1e-4, nullptr);
      w.append_frame(s);
      w.append_phase("settle", "equilibrium", 0, 1, 10);
    }
  }
  RunReader r(path);
  EXPECT_EQ(r.n_frames(), 5);
  EXPECT_EQ(r.n_nodes(), 2);
  EXPECT_EQ(r.n_bars(), 0);
  EXPECT_EQ(r.n_bodies(), 0);
  EXPECT_EQ(r.n_sensors(), 0);
  EXPECT_TRUE(r.bar_nodes().empty());
  EXPECT_TRUE(r.bar_cable().empty());
  EXPECT_TRUE(r.cable_names().empty());
  EXPECT_TRUE(r.anchor_nodes().empty());
  EXPECT_TRUE(r.body_shapes().empty());
  EXPECT_TRUE(r.sensor_names().empty());
  EXPECT_EQ(r.n_sensor_samples(), 5);
  EXPECT_EQ(r.sensor_times()[4], 4e-4);
  State s = sized_state(m);
  fill_frame(s, 3);
  EXPECT_EQ(r.positions(3), s.x);
  EXPECT_TRUE(r.bar_tension(3).empty());
  EXPECT_TRUE(r.body_position(3).empty());
  EXPECT_TRUE(r.body_orientation(3).empty());
  EXPECT_EQ(r.phases().size(), 5u);
  EXPECT_EQ(r.dataset_shape("/frames/bar_tension"), (std::vector<int64_t>{5, 0}));
}

TEST_F(IoTest, XdmfOfNodesWithoutElementsShowsThemAsVertices) {
  Model m;
  m.nodes.mass = {1, 2};
  m.nodes.x0 = {Vec3(0, 0, 0), Vec3(1, 0, 0)};
  m.nodes.name = {"a", "b"};
  const std::string path = file("run.h5");
  {
    RunWriter w(path, m, "v", "r");
    State s = sized_state(m);
    for (int k = 0; k < 3; ++k) {
      fill_frame(s, k);
      w.append_frame(s);
    }
  }
  write_xdmf(file("run.xdmf"), path);
  const RunReader r(path);
  EXPECT_EQ(r.dataset_shape("/xdmf/topology"), (std::vector<int64_t>{4}));  // 1 a, 1 b
  EXPECT_EQ(r.dataset_shape("/xdmf/points/2"), (std::vector<int64_t>{2, 3}));
  std::ifstream in(file("run.xdmf"));
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("0 = node"), std::string::npos);
}

TEST_F(IoTest, EmptyModelDoesNotCrash) {
  const Model m;
  const std::string path = file("run.h5");
  {
    RunWriter w(path, m, "v", "r");
    State s;
    w.append_frame(s);
    w.append_frame(s);
    w.flush();
  }
  {
    RunReader r(path);
    EXPECT_EQ(r.n_frames(), 2);
    EXPECT_EQ(r.n_nodes(), 0);
    EXPECT_TRUE(r.positions(1).empty());
    EXPECT_TRUE(r.node_names().empty());
  }
  write_xdmf(file("run.xdmf"), path);
  EXPECT_TRUE(fs::exists(file("run.xdmf")));
}

TEST_F(IoTest, PhaseTableRoundTrip) {
  const Model m = small_model();
  const std::string path = file("run.h5");
  const std::string long_name(100, 'x');
  {
    RunWriter w(path, m, "v", "r");
    w.append_phase("settle", "equilibrium", 0.0, 0.75, 37500);
    w.append_phase("impact_1", "dynamic", 0.75, 1.5, 37500);
    w.append_phase(long_name, "dynamic", 1.5, 2.0, 1);
  }
  RunReader r(path);
  auto p = r.phases();
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].name, "settle");
  EXPECT_EQ(p[0].type, "equilibrium");
  EXPECT_EQ(p[0].t_start, 0.0);
  EXPECT_EQ(p[0].t_end, 0.75);
  EXPECT_EQ(p[0].steps, 37500);
  EXPECT_EQ(p[1].name, "impact_1");
  EXPECT_EQ(p[1].type, "dynamic");
  EXPECT_EQ(p[1].t_start, 0.75);
  EXPECT_EQ(p[1].t_end, 1.5);
  // Without the Model's phase names (this small model has none), a name longer than the
  // 64-byte field is cut, not corrupted.
  EXPECT_EQ(p[2].name, long_name.substr(0, 63));
  EXPECT_EQ(p[2].steps, 1);
}

// Long UTF-8 phase names that differ only past 63 bytes come back whole and distinct
// (/topology/phase_names), and the rows' own cut stops at a character boundary.
TEST_F(IoTest, LongUtf8PhaseNamesKeptWhole) {
  Model m = small_model();
  std::string base =
      "d\xc3\xa9"
      "chargement apr\xc3\xa8"
      "s l'impact \xe2\x80\x94 ";
  while (base.size() < 62) base += "\xc3\xa9";  // two-byte characters across byte 63
  const std::string a = base +
                        "\xc3\xa9"
                        " premier",
                    b = base +
                        "\xc3\xa9"
                        " second";
  Phase p1, p2;
  p1.name = a;
  p2.name = b;
  m.phases = {p1, p2};
  const std::string path = file("run.h5");
  {
    RunWriter w(path, m, "v", "r");
    w.append_phase(a, "dynamic", 0.0, 1.0, 10);
    w.append_phase(b, "dynamic", 1.0, 2.0, 10);
  }
  const auto ph = RunReader(path).phases();
  ASSERT_EQ(ph.size(), 2u);
  EXPECT_EQ(ph[0].name, a);
  EXPECT_EQ(ph[1].name, b);
  // The fixed-size field of the rows (what other tools see) is valid UTF-8.
  const std::vector<PhaseRecord> cut = [&] {
    Model bare = small_model();
    const std::string p2path = file("bare.h5");
    {
      RunWriter w(p2path, bare, "v", "r");
      w.append_phase(a, "dynamic", 0.0, 1.0, 10);
    }
    return RunReader(p2path).phases();
  }();
  ASSERT_EQ(cut.size(), 1u);
  const std::string& c = cut[0].name;
  EXPECT_LE(c.size(), 63u);
  EXPECT_EQ(a.rfind(c, 0), 0u);
  ASSERT_FALSE(c.empty());
  // The cut is at a character boundary: the next byte of the full name starts a character.
  EXPECT_NE(static_cast<unsigned char>(a[c.size()]) & 0xC0, 0x80) << "cut inside a character";
}

// Expects f() to throw std::runtime_error whose message contains every piece.
template <class F>
void expect_error(F f, const std::vector<std::string>& pieces) {
  try {
    f();
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    for (const auto& p : pieces)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << "'" << e.what() << "' lacks '" << p << "'";
  }
}

TEST_F(IoTest, BadFilesGiveClearErrors) {
  const std::string missing = file("missing.h5");
  expect_error([&] { RunReader r(missing); }, {missing, "not found"});

  const std::string junk = file("junk.h5");
  {
    std::mt19937 rng(42);
    std::ofstream out(junk, std::ios::binary);
    for (int i = 0; i < 4096; ++i) out.put(static_cast<char>(rng() & 0xff));
  }
  expect_error([&] { RunReader r(junk); }, {junk, "not an HDF5 file"});

  // A valid signature with the rest cut off.
  const std::string good = file("good.h5"), cut = file("cut.h5");
  { RunWriter w(good, small_model(), "v", "r"); }
  {
    std::ifstream in(good, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream out(cut, std::ios::binary);
    out.write(bytes.data(), 200);
  }
  expect_error([&] { RunReader r(cut); }, {cut});

  // An HDF5 file that is not a run.
  const std::string other = file("other.h5");
  {
    hid_t f = H5Fcreate(other.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    hid_t g = H5Gcreate2(f, "/frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(g);
    H5Fclose(f);
  }
  expect_error([&] { RunReader r(other); }, {other, "missing dataset /frames/"});

  // Writing into a folder that does not exist names the file.
  const std::string nowhere = file("no/such/dir/run.h5");
  expect_error([&] { RunWriter w(nowhere, small_model(), "v", "r"); }, {nowhere, "create"});
}

// A child appends frames forever; SIGKILL it; every frame it reported must be readable.
TEST_F(IoTest, SurvivesSigkill) {
  const Model m = small_model();
  const std::string path = file("run.h5");
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    try {
      RunWriter w(path, m, "v", "r");
      State s = sized_state(m);
      for (int k = 0;; ++k) {
        fill_frame(s, k);
        for (int j = 0; j < 20; ++j) {
          double v[2] = {sensor_value(20 * k + j, 0), sensor_value(20 * k + j, 1)};
          w.append_sensors(1e-4 * (20 * k + j), v);
        }
        w.append_frame(s);
        int count = k + 1;
        if (::write(fds[1], &count, sizeof count) != sizeof count) ::_exit(3);
      }
    } catch (...) {
      ::_exit(2);
    }
  }
  ::close(fds[1]);
  int count = 0;
  while (count < 20) {
    ssize_t n = ::read(fds[0], &count, sizeof count);
    if (n != sizeof count) break;
  }
  ASSERT_GE(count, 20) << "child stopped early";

  // While the writer still runs, a SWMR reader already sees the flushed frames.
  {
    RunReader live(path);
    EXPECT_GE(live.n_frames(), 20);
    State s = sized_state(m);
    fill_frame(s, 19);
    EXPECT_EQ(live.positions(19), s.x);
    int before = live.n_frames();
    while (count < before + 5) {
      if (::read(fds[0], &count, sizeof count) != sizeof count) break;
    }
    live.refresh();
    EXPECT_GE(live.n_frames(), before + 5);
  }

  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "status " << status;
  ::close(fds[0]);

  RunReader r(path);
  ASSERT_GE(r.n_frames(), 20);
  ASSERT_GE(r.n_frames(), count);
  State s = sized_state(m);
  for (int k : {0, 19, count - 1}) {
    fill_frame(s, k);
    EXPECT_EQ(r.positions(k), s.x) << "frame " << k;
    EXPECT_EQ(r.frame_time(k), s.t);
    EXPECT_EQ(r.body_position(k), s.bx);
  }
  EXPECT_EQ(r.node_names(), m.nodes.name);
  EXPECT_EQ(r.attr("program_version"), "v");
  // Sensor rows go out with each frame, so at least 20 per reported frame survive.
  ASSERT_GE(r.n_sensor_samples(), 20 * count);
  EXPECT_EQ(r.sensor_series(1)[20 * 19 + 7], sensor_value(20 * 19 + 7, 1));
}

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// A whole dataset of run.h5 as doubles (any type HDF5 converts), read as a tool would.
std::vector<double> read_dataset(const std::string& path, const std::string& name) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  const hid_t sp = H5Dget_space(d);
  std::vector<double> v(static_cast<size_t>(H5Sget_simple_extent_npoints(sp)));
  const herr_t st = v.empty() ? 0 : H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(sp);
  H5Dclose(d);
  H5Fclose(f);
  if (st < 0) ADD_FAILURE() << "cannot read " << name;
  return v;
}

TEST_F(IoTest, XdmfIndexesEveryFrameAsWholeDatasets) {
  const Model m = small_model();
  const std::string path = file("run.h5");
  const int nf = 12;
  {
    RunWriter w(path, m, "v", "r");
    State s = sized_state(m);
    for (int k = 0; k < nf; ++k) {
      fill_frame(s, k);
      w.append_frame(s);
    }
  }
  const std::string xdmf = file("run.xdmf");
  write_xdmf(xdmf, path);
  write_xdmf(xdmf, path);  // a second index replaces the first's views
  std::ifstream in(xdmf);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string t = ss.str();
  EXPECT_EQ(t.rfind("<?xml", 0), 0u);
  EXPECT_EQ(count_of(t, "<Grid "), nf + 1);  // the temporal collection + one per frame
  EXPECT_EQ(count_of(t, "</Grid>"), nf + 1);
  EXPECT_EQ(count_of(t, "<Time "), nf);
  EXPECT_EQ(count_of(t, "CollectionType=\"Temporal\""), 1);
  EXPECT_EQ(count_of(t, "TopologyType=\"Mixed\""), nf);
  for (const char* a : {"force [N]", "element_kind", "element", "position [m]"})
    EXPECT_EQ(count_of(t, std::string("<Attribute Name=\"") + a + "\""), nf) << a;
  EXPECT_EQ(count_of(t, "<DataItem"), count_of(t, "</DataItem>"));
  EXPECT_EQ(count_of(t, "<"), count_of(t, ">"));
  EXPECT_EQ(count_of(t, "HyperSlab"), 0);  // meshio reads whole datasets only
  EXPECT_EQ(count_of(t, "run.h5:/xdmf/points/11<"), 2);
  EXPECT_EQ(count_of(t, dir_.string()), 0);  // relative: the folder can move
  EXPECT_NE(t.find("0 = cable"), std::string::npos);
  EXPECT_NE(t.find("</Xdmf>"), std::string::npos);

  // Frame 11's points: the 4 nodes as stored, then the blocks' vertices in the world.
  const RunReader r(path);
  const std::vector<double> p = read_dataset(path, "/xdmf/points/11");
  const int n_sphere = 2 + 7 * 16;  // poles + 7 rings of 16
  ASSERT_EQ(p.size(), 3u * (4 + n_sphere + 4));
  const std::vector<Vec3> x = r.positions(11), bx = r.body_position(11);
  const std::vector<Quat> bq = r.body_orientation(11);
  for (int i = 0; i < 4; ++i)
    for (int d = 0; d < 3; ++d) EXPECT_EQ(p[3 * i + d], x[i][d]);
  const int tet0 = 4 + n_sphere;  // the tetrahedron's vertex 3 is (0, 0, 1) in its body frame
  const Vec3 v3 = bx[1] + bq[1] * Vec3(0, 0, 1);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(p[3 * (tet0 + 3) + d], v3[d], 1e-12);
  const Vec3 pole = bx[0] + bq[0] * Vec3(0, 0, 0.4);  // the sphere's first vertex: its north pole
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(p[3 * 4 + d], pole[d], 1e-12);

  // Forces: the bars' stored values, then NaN for the block faces; the kinds per cell.
  const std::vector<double> force = read_dataset(path, "/xdmf/force/11");
  const std::vector<double> kind = read_dataset(path, "/xdmf/element_kind");
  const int n_tri = 2 * 16 * 7 + 4;  // sphere: 2 per quad band + the caps; tetrahedron: 4
  ASSERT_EQ(force.size(), 3u + n_tri);
  ASSERT_EQ(kind.size(), force.size());
  // This hand-made model has no contact segments: the index falls back to the cable bars.
  ASSERT_EQ(r.n_segments(), 0);
  const std::vector<float> seg = r.bar_tension(11);
  ASSERT_EQ(seg.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(force[i], seg[i]);
    EXPECT_EQ(kind[i], 0);
  }
  for (size_t i = 3; i < force.size(); ++i) {
    EXPECT_TRUE(std::isnan(force[i])) << i;
    EXPECT_EQ(kind[i], 1) << i;  // "block"
  }
  // Nothing but the targets is left in the folder (the temporary file was renamed).
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file();
  EXPECT_EQ(files, 2);
}

TEST_F(IoTest, JsonAtomicRoundTrip) {
  nlohmann::json j = {{"wall_s", 12.5},
                      {"steps", 150000},
                      {"phases", {{{"name", "impact"}, {"boulder_stopped", true}}}},
                      {"energy", {{"balance_error_rel", 1.25e-3}}}};
  const std::string path = file("summary.json");
  write_json_atomic(path, j);
  EXPECT_EQ(read_json(path), j);
  // Overwrite in place; still a single file.
  j["wall_s"] = 13.0;
  write_json_atomic(path, j);
  EXPECT_EQ(read_json(path), j);
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  std::ifstream in(path);
  std::string first, second;
  std::getline(in, first);
  std::getline(in, second);
  EXPECT_EQ(first, "{");
  EXPECT_EQ(second.rfind("  \"", 0), 0u) << second;  // 2-space indent

  expect_error([&] { read_json(file("none.json")); }, {file("none.json")});
  {
    std::ofstream bad(file("bad.json"));
    bad << "{\"a\": ";
  }
  expect_error([&] { read_json(file("bad.json")); }, {file("bad.json"), "invalid JSON"});
  expect_error([&] { write_json_atomic(file("no/dir/x.json"), j); }, {file("no/dir/x.json")});
}

}  // namespace
}  // namespace nf

namespace nf {
namespace {

// Every object of a file: its path and whether it is a dataset.
std::vector<std::string> datasets_of(const std::string& path) {
  std::vector<std::string> out;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  auto visit = [](hid_t, const char* name, const H5O_info_t* info, void* data) -> herr_t {
    if (info->type == H5O_TYPE_DATASET)
      static_cast<std::vector<std::string>*>(data)->push_back("/" + std::string(name));
    return 0;
  };
  H5Ovisit(f, H5_INDEX_NAME, H5_ITER_NATIVE, visit, &out);
  H5Fclose(f);
  return out;
}

// A real run describes itself: units on every dataset, the devices', clips' and sliding
// cables' names, and the devices' elongations, the anchors' reactions and the energy
// ledger at every frame, equal to what the state gives.
TEST_F(IoTest, RunFileDescribesItself) {
  Model m = load_model(std::string(NETFALL_SOURCE_DIR) + "/templates/scenes/barrier_small.toml",
                       {"phase.0.duration=0.05", "phase.1.duration=0.05"});
  RunOptions opt;
  opt.out_dir = dir_.string();
  const RunResult res = run(m, opt);
  ASSERT_TRUE(res.completed) << res.message;
  const std::string path = file("run.h5");
  for (const std::string& d : datasets_of(path)) {
    const RunReader r(path);
    EXPECT_FALSE(r.units(d).empty()) << d << " has no units attribute";
  }
  const RunReader r(path);
  EXPECT_EQ(r.units("/frames/positions"), "m");
  EXPECT_EQ(r.units("/sensors/values"), "N");
  EXPECT_EQ(r.units("/frames/energy"), "J");
  EXPECT_EQ(r.strings("/topology/dissipator_names"), m.dissipators.name);
  EXPECT_EQ(r.strings("/topology/sliding_cable_names"), m.sliding.name);
  EXPECT_EQ(r.strings("/topology/clip_names").size(), static_cast<size_t>(m.clips.size()));
  const int nf = r.n_frames(), nd = m.dissipators.size(), na = m.anchors.size();
  ASSERT_GT(nd, 0);
  const std::vector<double> elong = r.doubles("/frames/dissipator_elongation");
  const std::vector<double> reac = r.doubles("/frames/anchor_reaction");
  const std::vector<double> energy = r.doubles("/frames/energy");
  ASSERT_EQ(elong.size(), static_cast<size_t>(nf * nd));
  ASSERT_EQ(reac.size(), static_cast<size_t>(nf * na * 3));
  const std::vector<std::string> terms = r.strings("/topology/energy_terms");
  ASSERT_EQ(energy.size(), nf * terms.size());
  // The last frame is the final state: its rows are the state's, in float for forces.
  const State& s = res.state;
  const std::vector<Vec3> x = r.positions(nf - 1);
  for (int d = 0; d < nd; ++d) {
    const double e = (x[m.dissipators.n1[d]] - x[m.dissipators.n0[d]]).norm() - m.dissipators.rest_len[d];
    EXPECT_FLOAT_EQ(elong[(nf - 1) * nd + d], e) << m.dissipators.name[d];
  }
  for (int a = 0; a < na; ++a)
    for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(reac[((nf - 1) * na + a) * 3 + k], s.reaction[a][k]);
  const double* last = energy.data() + (nf - 1) * terms.size();
  EXPECT_EQ(terms[0], "kinetic_J");
  EXPECT_EQ(terms[6], "brakes_J");
  EXPECT_EQ(last[6], s.energy.brakes);
  EXPECT_GT(last[0] + last[1] + last[2], -1e300);  // finite
  // Sensor samples lie on each phase's uniform grid, the relaxation's too (its own step
  // changes as it settles: the samples are interpolated between steps).
  const std::vector<double> ts = r.sensor_times();
  const double period = 1.0 / m.output.force_rate;
  ASSERT_TRUE(m.phases[0].type == PhaseType::kEquilibrium);
  for (const PhaseRecord& ph : r.phases()) {
    int in = 0;
    for (double t : ts)
      if (t > ph.t_start && t <= ph.t_end) {
        const double k = (t - ph.t_start) / period;
        EXPECT_NEAR(k, std::round(k), 1e-6) << ph.name << " sample at " << t;
        ++in;
      }
    EXPECT_NEAR(in, (ph.t_end - ph.t_start) / period, 1.0) << ph.name;
  }
  // Brakes only ever dissipate: the column never decreases.
  for (int k = 1; k < nf; ++k) EXPECT_GE(energy[k * terms.size() + 6], energy[(k - 1) * terms.size() + 6]);
}

}  // namespace
}  // namespace nf
