// viz/render.cpp (and its camera, scene and output helpers): a small cable-net run is made
// in-process once, then rendered offscreen at 320 x 180; the PNGs are read back and looked
// at: not blank, the barrier in the middle, the border clear (nothing clipped).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include "camera.h"
#include "model/builder.h"
#include "output.h"
#include "procedures/runner.h"
#include "render.h"
#include "scene.h"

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
    // The side view of a flat net is a thin line under the space the boulder falls through.
    expect_good_picture(r.files[0], view, view != "side");
  }
}

TEST_F(VizRender, EveryNthFrameAndMovie) {
  nf::viz::RenderOptions o;
  o.width = 161;  // odd: the movie pads to even sizes
  o.height = 91;
  o.every = 10;
  o.movie = true;
  o.out_subdir = "every10";
  const int n = nf::RunReader(dir() + "/run.h5").n_frames();
  const auto r = nf::viz::render_run(dir(), o);
  EXPECT_EQ(r.frames_written, (n + 9) / 10);
  EXPECT_EQ(fs::path(r.files[1]).filename().string(), "frame_00010.png");
  const fs::path movie = fs::path(dir()) / "movie.mp4";
  ASSERT_TRUE(fs::exists(movie));
  EXPECT_GT(fs::file_size(movie), 1000u);
}

// A folder whose path holds '%' (which ffmpeg reads as a pattern) still gets its movie.
TEST_F(VizRender, MovieInAFolderWithAPercentSign) {
  TempDir d("pct%d%%");
  fs::copy_file(fs::path(dir()) / "run.h5", d.path / "run.h5");
  nf::viz::RenderOptions o;
  o.width = 96;
  o.height = 54;
  o.every = 20;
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
