// viz/render.cpp (and its camera, scene, timeline and output helpers, and the render bar of
// apps/progress.cpp): a small cable-net run is made in-process once, then rendered
// offscreen at 320 x 180; the PNGs are read back and looked at: not blank, the barrier in
// the middle, the border clear (nothing clipped).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <chrono>
#include <cstdio>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include "apps/progress.h"
#include "camera.h"
#include "model/builder.h"
#include "output.h"
#include "procedures/runner.h"
#include "render.h"
#include "scene.h"
#include "timeline.h"

namespace fs = std::filesystem;

namespace {

constexpr int kW = 320, kH = 180;

// A temporary folder removed at the end.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("netfall_viz_" + name + "_" + std::to_string(getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// An RGB picture read back from a PNG.
struct Picture {
  int w = 0, h = 0;
  std::vector<unsigned char> rgb;  // rows bottom to top (VTK order)
  const unsigned char* at(int x, int y) const { return &rgb[3 * (static_cast<size_t>(y) * w + x)]; }
};

Picture read_png(const std::string& path) {
  vtkNew<vtkPNGReader> r;
  r->SetFileName(path.c_str());
  r->Update();
  vtkImageData* img = r->GetOutput();
  Picture p;
  int dims[3];
  img->GetDimensions(dims);
  p.w = dims[0];
  p.h = dims[1];
  const int nc = img->GetNumberOfScalarComponents();
  const auto* src = static_cast<const unsigned char*>(img->GetScalarPointer());
  p.rgb.resize(3 * static_cast<size_t>(p.w) * p.h);
  for (size_t i = 0; i < static_cast<size_t>(p.w) * p.h; ++i)
    for (int c = 0; c < 3; ++c) p.rgb[3 * i + c] = src[nc * i + c];
  return p;
}

// The renderer's background: a vertical gradient, (0.80, 0.83, 0.87) at the bottom to
// (0.98, 0.98, 0.99) at the top. A pixel far from it shows something.
bool is_background(const Picture& p, int x, int y) {
  const double t = static_cast<double>(y) / (p.h - 1);
  const double bottom[3] = {0.80, 0.83, 0.87}, top[3] = {0.98, 0.98, 0.99};
  const unsigned char* c = p.at(x, y);
  for (int k = 0; k < 3; ++k)
    if (std::abs(c[k] - 255 * ((1 - t) * bottom[k] + t * top[k])) > 30) return false;
  return true;
}

double luminance_variance(const Picture& p) {
  double s = 0, s2 = 0;
  const size_t n = static_cast<size_t>(p.w) * p.h;
  for (size_t i = 0; i < n; ++i) {
    const double l = 0.299 * p.rgb[3 * i] + 0.587 * p.rgb[3 * i + 1] + 0.114 * p.rgb[3 * i + 2];
    s += l;
    s2 += l * l;
  }
  return s2 / n - (s / n) * (s / n);
}

// Share of non-background pixels in the box [x0, x1) x [y0, y1) (fractions of the size).
double coverage(const Picture& p, double x0, double x1, double y0, double y1) {
  int n = 0, fg = 0;
  for (int y = static_cast<int>(y0 * p.h); y < static_cast<int>(y1 * p.h); ++y)
    for (int x = static_cast<int>(x0 * p.w); x < static_cast<int>(x1 * p.w); ++x, ++n) fg += !is_background(p, x, y);
  return n ? static_cast<double>(fg) / n : 0;
}

// Share of background pixels on the outermost rows and columns.
double border_background(const Picture& p) {
  int n = 0, bg = 0;
  for (int x = 0; x < p.w; ++x, n += 2) bg += is_background(p, x, 0) + is_background(p, x, p.h - 1);
  for (int y = 0; y < p.h; ++y, n += 2) bg += is_background(p, 0, y) + is_background(p, p.w - 1, y);
  return static_cast<double>(bg) / n;
}

// The small run, made once: cable_net shrunk to 8 x 8 cells with short phases.
class VizRender : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    run_dir_ = new TempDir("run");
    try {
      make_run();
    } catch (const std::exception& e) {
      setup_error_ = new std::string(e.what());
    }
  }
  static void make_run() {
    const nf::Model m = nf::load_model(
        NETFALL_SOURCE_DIR "/templates/scenes/cable_net_launch.toml",
        {"cable_grid.0.cells_u=8", "cable_grid.0.cells_v=8", "sensor.0.segment=36", "sensor.1.anchor=net[0,4]",
         "output.frame_rate=200", "phase.0.duration=0.3", "phase.1.duration=0.12", "phase.2.duration=0.02"});
    nf::prepare_run_folder(run_dir_->path.string(), true);
    nf::RunOptions o;
    o.out_dir = run_dir_->path.string();
    const nf::RunResult r = nf::run(m, o);
    if (!r.completed) setup_error_ = new std::string(r.message);
  }
  // A failed suite set-up would show as "skipped" in ctest: fail every test instead.
  void SetUp() override {
    if (setup_error_) FAIL() << "suite set-up run failed: " << *setup_error_;
  }
  static void TearDownTestSuite() {
    delete run_dir_;
    run_dir_ = nullptr;
    delete setup_error_;
    setup_error_ = nullptr;
  }
  static std::string dir() { return run_dir_->path.string(); }
  static TempDir* run_dir_;
  static std::string* setup_error_;
};
TempDir* VizRender::run_dir_ = nullptr;
std::string* VizRender::setup_error_ = nullptr;

// Bounding box of the non-background pixels left of the legend and below the title, as
// fractions of the picture: x0, x1, y0, y1 (y up).
std::array<double, 4> scene_box(const Picture& p) {
  int x0 = p.w, x1 = -1, y0 = p.h, y1 = -1;
  for (int y = static_cast<int>(0.08 * p.h); y < static_cast<int>(0.82 * p.h); ++y)
    for (int x = 0; x < static_cast<int>(0.80 * p.w); ++x)
      if (!is_background(p, x, y)) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
  return {static_cast<double>(x0) / p.w, static_cast<double>(x1) / p.w, static_cast<double>(y0) / p.h,
          static_cast<double>(y1) / p.h};
}

// Not blank, the barrier spread over the picture, nothing cut at the border; with centre,
// also something in the middle of the picture.
void expect_good_picture(const std::string& file, const std::string& what, bool centre) {
  ASSERT_TRUE(fs::exists(file)) << file;
  const Picture p = read_png(file);
  ASSERT_EQ(p.w, kW) << what;
  ASSERT_EQ(p.h, kH) << what;
  EXPECT_GT(luminance_variance(p), 100.0) << what << ": picture nearly uniform";
  const auto box = scene_box(p);
  EXPECT_GT(box[1] - box[0], 0.4) << what << ": the barrier spans less than 40 % of the width";
  EXPECT_GT(0.5 * (box[0] + box[1]), 0.25) << what << ": the barrier is off to the left";
  EXPECT_LT(0.5 * (box[0] + box[1]), 0.65) << what << ": the barrier is off to the right";
  if (centre) {
    EXPECT_GT(coverage(p, 0.35, 0.65, 0.35, 0.65), 0.05) << what << ": nothing in the middle";
  }
  EXPECT_GT(border_background(p), 0.9) << what << ": the scene touches the border (clipped?)";
}

}  // namespace

TEST_F(VizRender, WritesKeyFramesThatShowTheBarrier) {
  nf::viz::RenderOptions o;
  o.width = kW;
  o.height = kH;
  const int n = nf::RunReader(dir() + "/run.h5").n_frames();
  ASSERT_GT(n, 10);
  o.frames = {0, n / 2, n - 1};
  const nf::viz::RenderResult r = nf::viz::render_run(dir(), o);
  ASSERT_EQ(r.frames_written, 3);
  ASSERT_EQ(r.files.size(), 3u);
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05d.png", n / 2);
  EXPECT_EQ(fs::path(r.files[1]).filename().string(), name);
  for (const auto& f : r.files) expect_good_picture(f, f, true);
  // Only the PNGs are left: no temporary files, no staging folders.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(fs::path(dir()) / "frames")) {
    EXPECT_EQ(e.path().extension(), ".png") << e.path();
    ++entries;
  }
  EXPECT_EQ(entries, 3);
  for (const auto& e : fs::directory_iterator(dir()))
    EXPECT_NE(e.path().filename().string()[0], '.') << "left behind: " << e.path();
}

TEST_F(VizRender, EveryPresetFramesTheBarrier) {
  // A frame in the middle of the impact: the boulder in the net.
  const nf::RunReader run(dir() + "/run.h5");
  std::vector<int> impact;
  for (int k = 0; k < run.n_frames(); ++k)
    if (run.frame_phase(k) == 1) impact.push_back(k);
  ASSERT_FALSE(impact.empty());
  for (const std::string& view : nf::viz::view_names()) {
    nf::viz::RenderOptions o;
    o.width = kW;
    o.height = kH;
    o.view = view;
    o.frames = {impact[impact.size() / 2]};
    o.out_subdir = "view_" + view;
    const auto r = nf::viz::render_run(dir(), o);
    ASSERT_EQ(r.frames_written, 1) << view;
    // With gravity down the page, front and side see the flat net edge-on: a thin line
    // under the space the boulder falls through.
    expect_good_picture(r.files[0], view, view != "side" && view != "front");
  }
}

TEST_F(VizRender, EveryNthFrame) {
  nf::viz::RenderOptions o;
  o.width = 161;  // odd
  o.height = 91;
  o.every = 10;
  o.out_subdir = "every10";
  const int n = nf::RunReader(dir() + "/run.h5").n_frames();
  const auto r = nf::viz::render_run(dir(), o);
  EXPECT_EQ(r.frames_written, (n + 9) / 10);
  EXPECT_EQ(fs::path(r.files[1]).filename().string(), "frame_00010.png");
  // --every thins frames, not a movie's clock.
  o.movie = true;
  EXPECT_THROW(nf::viz::render_run(dir(), o), std::runtime_error);
}

// A folder whose path holds '%' (which ffmpeg reads as a pattern) still gets its movie.
TEST_F(VizRender, MovieInAFolderWithAPercentSign) {
  TempDir d("pct%d%%");
  fs::copy_file(fs::path(dir()) / "run.h5", d.path / "run.h5");
  nf::viz::RenderOptions o;
  o.width = 96;
  o.height = 54;
  o.movie = true;
  nf::viz::render_run(d.path.string(), o);
  ASSERT_TRUE(fs::exists(d.path / "movie.mp4"));
  EXPECT_GT(fs::file_size(d.path / "movie.mp4"), 500u);
}

TEST_F(VizRender, BadOptionsAreRefusedBeforeAnyOutput) {
  nf::viz::RenderOptions o;
  o.out_subdir = "refused";
  o.view = "diagonal";
  try {
    nf::viz::render_run(dir(), o);
    ADD_FAILURE() << "unknown view accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("front, side, top, iso"), std::string::npos) << e.what();
  }
  o.view = "iso";
  o.frames = {100000};
  EXPECT_THROW(nf::viz::render_run(dir(), o), std::runtime_error);
  o.frames.clear();
  o.width = 4;
  EXPECT_THROW(nf::viz::render_run(dir(), o), std::runtime_error);
  EXPECT_FALSE(fs::exists(fs::path(dir()) / "refused"));
  int w = 0, h = 0;
  nf::viz::parse_size("640x360", w, h);
  EXPECT_EQ(w, 640);
  EXPECT_EQ(h, 360);
  EXPECT_THROW(nf::viz::parse_size("640*360", w, h), std::runtime_error);
  EXPECT_THROW(nf::viz::parse_size("640x", w, h), std::runtime_error);
}

TEST_F(VizRender, MovieWithoutFfmpegSaysSoBeforeRendering) {
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  setenv("PATH", "/nonexistent", 1);
  nf::viz::RenderOptions o;
  o.width = kW;
  o.height = kH;
  o.movie = true;
  o.out_subdir = "no_ffmpeg";
  try {
    nf::viz::render_run(dir(), o);
    ADD_FAILURE() << "rendered a movie without ffmpeg";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("install ffmpeg"), std::string::npos) << e.what();
  }
  setenv("PATH", path.c_str(), 1);
  EXPECT_FALSE(fs::exists(fs::path(dir()) / "no_ffmpeg"));
}

TEST(VizRenderErrors, MissingRunFileSaysSoAndWritesNothing) {
  TempDir d("missing");
  try {
    nf::viz::render_run(d.path.string(), {});
    ADD_FAILURE() << "rendered a folder without run.h5";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no run.h5"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_empty(d.path));
  EXPECT_THROW(nf::viz::render_run((d.path / "nowhere").string(), {}), std::runtime_error);
}

TEST(VizRenderErrors, CorruptRunFileSaysSoAndWritesNothing) {
  TempDir d("corrupt");
  std::ofstream(d.path / "run.h5") << "this is not an HDF5 file\n";
  try {
    nf::viz::render_run(d.path.string(), {});
    ADD_FAILURE() << "rendered a corrupt run.h5";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("run.h5"), std::string::npos) << m;
    EXPECT_NE(m.find("corrupt or not a run file"), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(d.path / "frames"));
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d.path)) ++entries;
  EXPECT_EQ(entries, 1);  // run.h5 only
}

TEST(VizOutput, StagedFolderIsAllOrNothing) {
  TempDir d("staged");
  fs::create_directories(d.path / "frames");
  std::ofstream(d.path / "frames" / "frame_00000.png") << "old";
  std::ofstream(d.path / "frames" / "my_photo.png") << "mine";  // a user's file
  {
    nf::viz::StagedFolder s(d.path.string(), "frames");
    std::ofstream(fs::path(s.staging()) / "frame_00010.png") << "new";
    // Dropped without commit: as if rendering failed half-way.
  }
  EXPECT_TRUE(fs::exists(d.path / "frames" / "frame_00000.png"));
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d.path)) ++entries;
  EXPECT_EQ(entries, 1);
  {
    nf::viz::StagedFolder s(d.path.string(), "frames");
    std::ofstream(fs::path(s.staging()) / "frame_00010.png") << "new";
    s.commit();
  }
  // netfall's old frames are replaced; the user's file is kept.
  EXPECT_TRUE(fs::exists(d.path / "frames" / "frame_00010.png"));
  EXPECT_FALSE(fs::exists(d.path / "frames" / "frame_00000.png"));
  std::ifstream mine(d.path / "frames" / "my_photo.png");
  std::string text;
  mine >> text;
  EXPECT_EQ(text, "mine");
}

TEST(VizCamera, BarrierAxesFollowTheNet) {
  using nf::Vec3;
  // A flat net (x-y) with the boulder above: normal +z; along a world axis; up in-plane.
  std::vector<Vec3> flat;
  for (int i = 0; i <= 4; ++i)
    for (int j = 0; j <= 4; ++j) flat.emplace_back(i, j, 0);
  auto a = nf::viz::barrier_axes(flat, {Vec3(2, 2, 3)});
  EXPECT_NEAR(a.normal.z(), 1, 1e-9);
  EXPECT_NEAR(std::abs(a.along.x()) + std::abs(a.along.y()), 1, 1e-9);
  EXPECT_NEAR(a.up.z(), 0, 1e-9);
  // A vertical net (x-z) hit from +y: normal +y, along x, up z.
  std::vector<Vec3> wall;
  for (int i = 0; i <= 6; ++i)
    for (int k = 0; k <= 2; ++k) wall.emplace_back(0.5 * i, 0, 0.5 * k);
  a = nf::viz::barrier_axes(wall, {Vec3(1.5, 4, 0.5)});
  EXPECT_NEAR(a.normal.y(), 1, 1e-9);
  EXPECT_NEAR(a.along.x(), 1, 1e-9);
  EXPECT_NEAR(a.up.z(), 1, 1e-9);
  // Presets: front looks along the normal, top from +z; unknown names are refused.
  EXPECT_NEAR(nf::viz::view_direction(a, "front").to_camera.y(), 1, 1e-9);
  EXPECT_NEAR(nf::viz::view_direction(a, "top").to_camera.z(), 1, 1e-9);
  EXPECT_NEAR(std::abs(nf::viz::view_direction(a, "side").to_camera.x()), 1, 1e-9);
  EXPECT_THROW(nf::viz::view_direction(a, "bottom"), std::runtime_error);
  // A line of two nodes (one dissipator) still gets a usable frame.
  a = nf::viz::barrier_axes({Vec3(0, 0, 0), Vec3(0, 0, 2)}, {});
  for (const std::string& v : nf::viz::view_names()) {
    const auto d = nf::viz::view_direction(a, v);
    EXPECT_NEAR(d.to_camera.norm(), 1, 1e-9) << v;
    EXPECT_NEAR(d.up.norm(), 1, 1e-9) << v;
    EXPECT_NEAR(d.up.dot(d.to_camera), 0, 1e-9) << v;
  }
}

TEST(VizCamera, ParkedBoulderIsOutOfTheScene) {
  using nf::Vec3;
  const std::vector<Vec3> net = {Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(0, 0, 2), Vec3(4, 0, 2)};
  // Body 0 parked 20 m upstream, body 1 waiting just in front of the net.
  const nf::viz::BoulderPresence p(net, {Vec3(2, 20, 1), Vec3(2, 1, 1)});
  EXPECT_FALSE(p.in_scene(0, Vec3(2, 20, 1)));
  EXPECT_TRUE(p.in_scene(0, Vec3(2, 0.5, 1)));  // launched
  EXPECT_TRUE(p.in_scene(1, Vec3(2, 1, 1)));
  EXPECT_FALSE(p.in_scene(0, Vec3(NAN, 0, 0)));
}

TEST(VizCamera, FitKeepsEveryPointOnScreen) {
  using nf::Vec3;
  std::vector<Vec3> wall;
  for (int i = 0; i <= 10; ++i)
    for (int k = 0; k <= 2; ++k) wall.emplace_back(1.0 * i, 0, 1.0 * k);
  const auto axes = nf::viz::barrier_axes(wall, {});
  for (const std::string& v : nf::viz::view_names()) {
    const auto dir = nf::viz::view_direction(axes, v);
    nf::viz::CameraFit fit(axes, dir);
    for (const Vec3& p : wall) fit.add(p);
    const nf::viz::CameraPose c = fit.solve(1280, 720);
    EXPECT_GT(c.view_height, 0) << v;
    // Project every point as VTK would (window centre shift included).
    const Vec3 back = (c.position - c.focal).normalized(), up = c.up, right = up.cross(back);
    const double tan_v = std::tan(0.5 * c.view_angle * M_PI / 180), aspect = 1280.0 / 720;
    const nf::viz::ScreenArea area;
    for (const Vec3& p : wall) {
      const Vec3 q = p - c.position;
      const double depth = -q.dot(back);
      double X, Y;
      if (c.parallel) {
        X = q.dot(right) / (c.parallel_scale * aspect);
        Y = q.dot(up) / c.parallel_scale;
      } else {
        X = q.dot(right) / (depth * tan_v * aspect);
        Y = q.dot(up) / (depth * tan_v);
      }
      X -= c.window_center[0];
      Y -= c.window_center[1];
      EXPECT_GE(X, area.x0 - 1e-6) << v;
      EXPECT_LE(X, area.x1 + 1e-6) << v;
      EXPECT_GE(Y, area.y0 - 1e-6) << v;
      EXPECT_LE(Y, area.y1 + 1e-6) << v;
    }
  }
}

TEST(VizLegend, NiceScale) {
  EXPECT_DOUBLE_EQ(nf::viz::nice_ceil(187.3), 200);
  EXPECT_DOUBLE_EQ(nf::viz::nice_ceil(8.1), 10);
  EXPECT_DOUBLE_EQ(nf::viz::nice_ceil(0.9), 1);
  EXPECT_DOUBLE_EQ(nf::viz::nice_ceil(36), 40);
  EXPECT_DOUBLE_EQ(nf::viz::nice_ceil(0), 1);
  EXPECT_EQ(nf::viz::legend_decimals(200), 0);
  EXPECT_EQ(nf::viz::legend_decimals(10), 1);  // 2.5, 5.0, 7.5
  EXPECT_EQ(nf::viz::legend_decimals(1), 2);   // 0.25
}

// ---- issue 16, item 8: the colour scale follows the run, and the picture says what it is.

TEST(VizLegend, NiceScaleRoundsUpByAtMostHalf) {
  EXPECT_DOUBLE_EQ(nf::viz::nice_ceil(5.2), 6);    // 0, 1.5, 3, 4.5, 6
  EXPECT_DOUBLE_EQ(nf::viz::nice_ceil(11), 12);    // 0, 3, 6, 9, 12
  EXPECT_DOUBLE_EQ(nf::viz::nice_ceil(14.1), 16);  // 0, 4, 8, 12, 16
  for (double v : {0.7, 1.3, 2.9, 4.4, 7.7, 13.0, 21.0, 33.0, 47.0, 61.0, 95.0, 187.3})
    EXPECT_LE(nf::viz::nice_ceil(v), 1.5 * v + 1e-9) << v;
}

TEST(VizLegend, ScaleIsThe95thPercentileOfTheSegmentsPeaksNotTheRunsPeak) {
  // 100 ring sides peaking at 1 ... 100 kN and 5 cables at 1000 kN: the net spans the scale,
  // the cables show above it.
  std::vector<float> peaks;
  for (int i = 1; i <= 100; ++i) peaks.push_back(1000.f * i);
  for (int i = 0; i < 5; ++i) peaks.push_back(1e6f);
  peaks.push_back(NAN);  // an unstable frame's value is left out
  const nf::viz::ColourScale c = nf::viz::colour_scale(peaks, true);
  EXPECT_NEAR(c.percentile_N, 100e3, 1e-6);
  EXPECT_NEAR(c.top_N, 100e3, 1e-6);
  EXPECT_NEAR(c.peak_N, 1e6, 1e-6);
  EXPECT_NE(c.text.find("0-100 kN"), std::string::npos) << c.text;
  EXPECT_NE(c.text.find("95 %"), std::string::npos) << c.text;
  EXPECT_NE(c.text.find("peak of the impact 1000 kN"), std::string::npos) << c.text;
  EXPECT_NE(c.text.find("red: above the scale"), std::string::npos) << c.text;
  // A scale set by the caller says so.
  const nf::viz::ColourScale g = nf::viz::colour_scale(peaks, true, 250e3);
  EXPECT_TRUE(g.given);
  EXPECT_NEAR(g.top_N, 250e3, 1e-6);
  EXPECT_NE(g.text.find("0-250 kN"), std::string::npos) << g.text;
}

TEST_F(VizRender, ColourScaleIsTheRunsAndIsStatedAboveTheLegend) {
  nf::viz::RenderOptions o;
  o.width = kW;
  o.height = kH;
  const int n = nf::RunReader(dir() + "/run.h5").n_frames();
  o.frames = {n / 2};
  o.out_subdir = "scale_a";
  const auto a = nf::viz::render_run(dir(), o);
  // Over the impact, from the segments' peaks; rounded up by at most half.
  EXPECT_TRUE(a.scale.from_impact);
  EXPECT_GT(a.scale.percentile_N, 0);
  EXPECT_GE(a.scale.top_N, a.scale.percentile_N);
  EXPECT_LE(a.scale.top_N, 1.5 * a.scale.percentile_N + 1);
  EXPECT_LE(a.scale.percentile_N, a.scale.peak_N);
  EXPECT_NE(a.scale.text.find("95 %"), std::string::npos) << a.scale.text;
  // Another render of the run (other frames, a movie) gets the same scale.
  o.frames = {0, n - 1};
  o.view = "side";
  o.out_subdir = "scale_b";
  const auto b = nf::viz::render_run(dir(), o);
  EXPECT_DOUBLE_EQ(a.scale.top_N, b.scale.top_N);
  EXPECT_EQ(a.scale.text, b.scale.text);
  // The note is drawn at the top right, above the legend (nothing was there before).
  const Picture p = read_png(a.files[0]);
  EXPECT_GT(coverage(p, 0.55, 0.99, 0.88, 0.99), 0.01) << "no scale note above the legend";
}

// ---- item 9: the movie shows the impact window in slow motion, time-stamped.

namespace {
std::vector<nf::PhaseRecord> three_phases() {
  return {{"settle", "equilibrium", 0.0, 1.0, 100},
          {"impact", "impact", 1.0, 1.4, 100},
          {"hold", "equilibrium", 1.4, 4.4, 100}};
}
}  // namespace

TEST(VizTimeline, ImpactWindowRunsFromJustBeforeContactToTheEndOfBraking) {
  const nlohmann::json summary =
      nlohmann::json::array({{{"name", "settle"}},
                             {{"name", "impact"}, {"first_contact_s", 1.1}, {"braking_time_s", 0.16}},
                             {{"name", "hold"}}});
  auto w = nf::viz::impact_windows(three_phases(), summary, 4.4);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NEAR(w[0].t0, 1.1 - 0.04, 1e-12);  // a quarter of the braking time before contact
  EXPECT_NEAR(w[0].t1, 1.1 + 0.16 + 0.04, 1e-12);
  EXPECT_NEAR(w[0].t_contact, 1.1, 1e-12);
  EXPECT_EQ(w[0].phase, "impact");
  // Never before the launch (the block waits out of the scene until then).
  nlohmann::json early = summary;
  early[1]["first_contact_s"] = 1.01;
  w = nf::viz::impact_windows(three_phases(), early, 4.4);
  EXPECT_NEAR(w[0].t0, 1.0, 1e-12);
  // No braking end (the block went through): to the end of the phase.
  nlohmann::json through = summary;
  through[1]["braking_time_s"] = nullptr;
  w = nf::viz::impact_windows(three_phases(), through, 4.4);
  EXPECT_NEAR(w[0].t1, 1.4, 1e-12);
  // No summary (a killed run): the whole impact phase, ending at the last frame.
  w = nf::viz::impact_windows(three_phases(), nullptr, 1.3);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NEAR(w[0].t0, 1.0, 1e-12);
  EXPECT_NEAR(w[0].t1, 1.3, 1e-12);
  EXPECT_LT(w[0].t_contact, 0);
  // No impact phase: no window.
  EXPECT_TRUE(nf::viz::impact_windows({{"settle", "equilibrium", 0, 1, 10}}, nullptr, 1).empty());
}

TEST(VizTimeline, MovieClockIsRealTimeScaled) {
  std::vector<double> times;
  for (int k = 0; k <= 2200; ++k) times.push_back(0.002 * k);  // 500 frames per second, 4.4 s
  const std::vector<nf::viz::TimeWindow> w = {{1.06, 1.30, 1.1, "impact"}};
  // Automatic: at most one run frame per movie frame (500 / 25 = 20), every frame distinct.
  nf::viz::MoviePlan p = nf::viz::plan_movie(times, w, 25, 0);
  EXPECT_DOUBLE_EQ(p.slow_motion, 20);
  ASSERT_EQ(p.frames.size(), 121u);  // 0.24 s in steps of 2 ms
  for (size_t i = 0; i < p.frames.size(); ++i) {
    EXPECT_NEAR(times[p.frames[i]], 1.06 + 0.002 * i, 1e-9);
    if (i) {
      EXPECT_GT(p.frames[i], p.frames[i - 1]);
    }
  }
  EXPECT_NEAR(p.seconds, 121 / 25.0, 1e-12);
  // A stated factor: 50x slower shows each run frame 2.5 times on average.
  p = nf::viz::plan_movie(times, w, 25, 50);
  EXPECT_DOUBLE_EQ(p.slow_motion, 50);
  EXPECT_EQ(p.frames.size(), 301u);
  // The whole run: about 12 s of movie, rounded down (12 / 4.4 = 2.7 -> 2.5).
  EXPECT_DOUBLE_EQ(nf::viz::auto_slow_motion(4.4, 0.002, 25), 2.5);
  EXPECT_NE(nf::viz::playback_text(20).find("slow motion 20x: 1 s of movie shows 50 ms"), std::string::npos)
      << nf::viz::playback_text(20);
  EXPECT_EQ(nf::viz::playback_text(1), "real time");
  EXPECT_NE(nf::viz::playback_text(0.25).find("time-lapse 4x"), std::string::npos);
}

TEST_F(VizRender, MovieDefaultsToTheImpactWindowInSlowMotion) {
  const nf::RunReader run(dir() + "/run.h5");
  const std::vector<double> times = run.frame_times();
  nf::viz::RenderOptions o;
  o.width = 96;
  o.height = 54;
  o.movie = true;
  o.out_subdir = "movie_impact";
  const auto r = nf::viz::render_run(dir(), o);
  const auto windows = nf::viz::impact_windows(run, dir());
  ASSERT_EQ(windows.size(), 1u);
  ASSERT_EQ(r.window.size(), 2u);
  EXPECT_DOUBLE_EQ(r.window[0], windows[0].t0);
  EXPECT_DOUBLE_EQ(r.window[1], windows[0].t1);
  // Every frame of the movie lies in the impact phase (none of the settling, not even its
  // last at the launch instant: the block not launched yet).
  for (const std::string& f : r.files) {
    const int k = std::stoi(fs::path(f).stem().string().substr(6));
    EXPECT_EQ(run.frame_phase(k), 1) << f;
    EXPECT_GE(times[k], windows[0].t0 - 1e-9) << f;
    EXPECT_LE(times[k], windows[0].t1 + 1e-9) << f;
  }
  // Slow motion at a stated factor: the test run writes 200 frames/s, so 200 / 25 = 8,
  // rounded down to 5.
  EXPECT_DOUBLE_EQ(r.slow_motion, 5);
  EXPECT_NEAR(r.movie_seconds, (std::floor((windows[0].t1 - windows[0].t0) * 25 * 5 + 1e-9) + 1) / 25, 1e-9);
  ASSERT_TRUE(fs::exists(fs::path(dir()) / "movie.mp4"));
  // --window all: the whole run.
  o.window = "all";
  o.out_subdir = "movie_all";
  const auto all = nf::viz::render_run(dir(), o);
  EXPECT_NEAR(all.window.front(), times.front(), 1e-12);
  EXPECT_NEAR(all.window.back(), times.back(), 1e-12);
  EXPECT_GT(all.frames_written, r.frames_written);
  // Without a movie the default stays the whole run (the key frames' and series' contract).
  nf::viz::RenderOptions s;
  s.width = 96;
  s.height = 54;
  s.out_subdir = "series_all";
  EXPECT_EQ(nf::viz::render_run(dir(), s).frames_written, run.n_frames());
  s.window = "impact";
  s.out_subdir = "series_impact";
  EXPECT_EQ(nf::viz::render_run(dir(), s).frames_written, static_cast<int>(nf::viz::frames_in(times, windows).size()));
  s.window = "later";
  EXPECT_THROW(nf::viz::render_run(dir(), s), std::runtime_error);
}

// ---- item 10: gravity down the page; iso looks into the bag.

TEST(VizCamera, GravityPointsDownThePageInEveryViewButTop) {
  using nf::Vec3;
  // A drop rig (barrier_a, barrier_small): the net in the x-z plane, posts along +z out of
  // the rock face, the block above (+y), gravity along -y.
  std::vector<Vec3> net;
  for (int i = 0; i <= 10; ++i)
    for (int k = 0; k <= 4; ++k) net.emplace_back(0.5 * i, 0, 0.25 * k);
  // And a field barrier: the same net upright, the block upslope, gravity -z.
  struct Case {
    const char* name;
    Vec3 gravity, boulder, outward;
  };
  for (const Case& c : {Case{"drop rig", Vec3(0, -9.81, 0), Vec3(2.5, 3, 0.5), Vec3(0, 0, 1)},
                        Case{"field", Vec3(0, 0, -9.81), Vec3(2.5, 3, 0.5), Vec3(0, 0, 1)}}) {
    const Vec3 up = -c.gravity.normalized();
    const auto a = nf::viz::barrier_axes(net, {c.boulder}, {}, c.gravity, c.outward);
    EXPECT_NEAR(a.down.dot(c.gravity.normalized()), 1, 1e-12) << c.name;
    for (const char* v : {"front", "side"}) {
      const auto d = nf::viz::view_direction(a, v);
      EXPECT_NEAR(d.up.dot(up), 1, 1e-9) << c.name << " " << v << ": up is not against gravity";
      EXPECT_NEAR(d.to_camera.dot(up), 0, 1e-9) << c.name << " " << v << ": not horizontal";
    }
    const auto iso = nf::viz::view_direction(a, "iso");
    // Gravity straight down the page: up is the world's up seen from the camera.
    const Vec3 seen = (up - up.dot(iso.to_camera) * iso.to_camera).normalized();
    EXPECT_NEAR(iso.up.dot(seen), 1, 1e-9) << c.name;
    // From the impact side, raised: it looks down into the bag.
    EXPECT_GT(iso.to_camera.dot(a.normal), 0.45) << c.name;
    EXPECT_GT(iso.to_camera.dot(up), 0.3) << c.name;
    EXPECT_NEAR(nf::viz::view_direction(a, "top").to_camera.dot(up), 1, 1e-9) << c.name;
  }
  // Side: the impact runs left to right (screen-right is up x to_camera) when it is horizontal.
  const auto field = nf::viz::barrier_axes(net, {Vec3(2.5, 3, 0.5)}, {}, Vec3(0, 0, -9.81));
  const auto side = nf::viz::view_direction(field, "side");
  EXPECT_GT(side.up.cross(side.to_camera).dot(-field.normal), 0.99);
  // The drop rig's front faces the net from where it stands out of the rock face (+z): the
  // bag sags down the page, seen edge-on.
  const auto rig = nf::viz::barrier_axes(net, {Vec3(2.5, 3, 0.5)}, {}, Vec3(0, -9.81, 0), Vec3(0, 0, 1));
  EXPECT_NEAR(nf::viz::view_direction(rig, "front").to_camera.z(), 1, 1e-9);
}

TEST(VizRenderGravity, TheRunsGravityIsTheCamerasDown) {
  // A small run whose gravity is along -y (a drop rig's): its side view's up is +y.
  TempDir d("gravity");
  const nf::Model m =
      nf::load_model(NETFALL_SOURCE_DIR "/templates/scenes/cable_net_launch.toml",
                     {"cable_grid.0.cells_u=4", "cable_grid.0.cells_v=4", "sensor.0.segment=4",
                      "sensor.1.anchor=net[0,2]", "solver.gravity=[0.0, -9.81, 0.0]", "output.frame_rate=100",
                      "phase.0.duration=0.02", "phase.1.duration=0.02", "phase.2.duration=0.01"});
  nf::prepare_run_folder(d.path.string(), true);
  nf::RunOptions ro;
  ro.out_dir = d.path.string();
  ASSERT_TRUE(nf::run(m, ro).completed);
  for (const char* view : {"front", "side", "iso"}) {
    nf::viz::RenderOptions o;
    o.width = 96;
    o.height = 54;
    o.view = view;
    o.frames = {0};
    o.out_subdir = std::string("g_") + view;
    const auto r = nf::viz::render_run(d.path.string(), o);
    const nf::Vec3 back = (r.camera.position - r.camera.focal).normalized();
    const nf::Vec3 seen = (nf::Vec3(0, 1, 0) - back.y() * back).normalized();
    EXPECT_NEAR(r.camera.up.dot(seen), 1, 1e-9) << view << ": gravity not down the page";
  }
}

// ---- item 11: `netfall render` reports progress as `netfall run` does.

namespace {
// What f holds, from its start.
std::string read_all(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) s.append(buf, n);
  return s;
}
}  // namespace

TEST(VizProgress, RenderBarOnATerminalAfterASecondAndOneLinePerStage) {
  {
    std::FILE* f = std::tmpfile();
    nf::app::RenderBar bar(false, true, f);
    bar.stage_start("frames", 2, 3, 100);
    bar.update(0, 0.2);
    bar.update(10, 0.5);  // under a second: no bar yet
    EXPECT_EQ(read_all(f), "");
    bar.update(50, 1.5);
    const std::string drawn = read_all(f);
    EXPECT_EQ(drawn.rfind("\rrender [2/3] frames", 0), 0u) << drawn;
    EXPECT_NE(drawn.find("[###############...............]"), std::string::npos) << drawn;
    EXPECT_NE(drawn.find("50/100 frames"), std::string::npos) << drawn;
    EXPECT_NE(drawn.find("ETA 1 s"), std::string::npos) << drawn;
    bar.stage_end(2.2);
    const std::string all = read_all(f);
    EXPECT_NE(all.find("\r\033[Krender 2/3 'frames' done in 2.000 s (100 frames)\n"), std::string::npos) << all;
    std::fclose(f);
  }
  {
    // Not a terminal: one line per stage, no bar.
    std::FILE* f = std::tmpfile();
    nf::app::RenderBar bar(false, false, f);
    bar.stage_start("frames", 2, 3, 100);
    bar.update(0, 0.0);
    bar.update(50, 1.5);
    bar.stage_end(3.0);
    EXPECT_EQ(read_all(f), "render 2/3 'frames' done in 3.000 s (100 frames)\n");
    std::fclose(f);
  }
  {
    std::FILE* f = std::tmpfile();
    nf::app::RenderBar bar(true, true, f);
    bar.stage_start("frames", 2, 3, 100);
    bar.update(50, 1.5);
    bar.stage_end(3.0);
    EXPECT_EQ(read_all(f), "");
    std::fclose(f);
  }
}

namespace {
struct Recorder : nf::viz::RenderProgress {
  std::vector<std::string> stages;
  std::vector<int> items, last_done;
  bool monotone = true;
  void stage_start(const std::string& name, int index, int count, int n) override {
    stages.push_back(name + " " + std::to_string(index) + "/" + std::to_string(count));
    items.push_back(n);
    last_done.push_back(-1);
  }
  void update(int done, double) override {
    monotone = monotone && done >= last_done.back() && done <= items.back();
    last_done.back() = done;
  }
  void stage_end(double) override {}
};
}  // namespace

TEST_F(VizRender, RenderReportsItsStages) {
  Recorder rec;
  nf::viz::RenderOptions o;
  o.width = 96;
  o.height = 54;
  o.movie = true;
  o.out_subdir = "progress";
  o.progress = &rec;
  const auto r = nf::viz::render_run(dir(), o);
  ASSERT_EQ(rec.stages, (std::vector<std::string>{"reading 1/3", "frames 2/3", "movie 3/3"}));
  EXPECT_EQ(rec.items[1], r.frames_written);
  EXPECT_TRUE(rec.monotone);
}

namespace {
// Runs argv with stdout and stderr into one string: under a pseudo-terminal (tty) or into
// a pipe. Returns the exit status.
int run_command(const std::vector<std::string>& argv, bool tty, std::string& output) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  int fd = -1;
  pid_t pid = -1;
  if (tty) {
    pid = forkpty(&fd, nullptr, nullptr, nullptr);
  } else {
    int p[2];
    if (pipe(p) != 0) return -1;
    pid = fork();
    if (pid == 0) {
      dup2(p[1], 1);
      dup2(p[1], 2);
      close(p[0]);
      close(p[1]);
    } else {
      close(p[1]);
      fd = p[0];
    }
  }
  if (pid < 0) return -1;
  if (pid == 0) {
    execv(args[0], args.data());
    _exit(127);
  }
  char buf[4096];
  for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;) output.append(buf, static_cast<size_t>(n));
  close(fd);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
}  // namespace

TEST_F(VizRender, CommandShowsProgressLikeRun) {
  TempDir d("cli");
  fs::copy_file(fs::path(dir()) / "run.h5", d.path / "run.h5");
  fs::copy_file(fs::path(dir()) / "summary.json", d.path / "summary.json");
  const std::string bin = NETFALL_BIN;
  // Not a terminal: one line per stage, then what was written.
  std::string out;
  ASSERT_EQ(run_command({bin, "render", d.path.string(), "--movie", "--size", "96x54"}, false, out), 0) << out;
  EXPECT_NE(out.find("render 1/3 'reading' done in"), std::string::npos) << out;
  EXPECT_NE(out.find("render 2/3 'frames' done in"), std::string::npos) << out;
  EXPECT_NE(out.find("render 3/3 'movie' done in"), std::string::npos) << out;
  EXPECT_EQ(out.find('\r'), std::string::npos) << out;
  EXPECT_NE(out.find("slow motion 5x"), std::string::npos) << out;
  EXPECT_NE(out.find("95 %"), std::string::npos) << out;
  // --quiet: nothing.
  out.clear();
  ASSERT_EQ(run_command({bin, "render", d.path.string(), "--movie", "--size", "96x54", "--quiet"}, false, out), 0);
  EXPECT_EQ(out, "");
  // A terminal: the bar once the render has taken a second (a render of every frame at
  // 1280 x 720 takes several here), and the same lines.
  out.clear();
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run_command({bin, "render", d.path.string(), "--movie", "--window", "all"}, true, out), 0) << out;
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(out.find("render 2/3 'frames' done in"), std::string::npos) << out;
  if (took > 2.0) {
    EXPECT_NE(out.find("\rrender [2/3] frames"), std::string::npos) << out;
  }
  // --every with --movie is a usage error.
  out.clear();
  EXPECT_EQ(run_command({bin, "render", d.path.string(), "--movie", "--every", "2"}, false, out), 2) << out;
}
