// render_run: checks, one streaming pass for the colour scale and the camera, then one
// pipeline rendering frame after frame into a staged frames folder. See render.h.
#include "render.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <stdexcept>

#include <vtkCamera.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkLight.h>
#include <vtkRenderer.h>

#include "camera.h"
#include "egl_context.h"
#include "io/run_file.h"
#include "output.h"
#include "scene.h"

namespace nf::viz {
namespace fs = std::filesystem;

namespace {

std::unique_ptr<RunReader> open_run(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error("run folder " + dir + " not found");
  const std::string path = (fs::path(dir) / "run.h5").string();
  if (!fs::exists(path, ec))
    throw std::runtime_error(dir +
                             " holds no run.h5 (is it a run folder? make one "
                             "with `netfall run SCENE --out " +
                             dir + "`)");
  std::unique_ptr<RunReader> r;
  try {
    r = std::make_unique<RunReader>(path);
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot read " + path + " (corrupt or not a run file): " + e.what());
  }
  if (r->n_frames() == 0) throw std::runtime_error(path + " holds no frames");
  return r;
}

std::vector<int> select_frames(const RunReader& r, const RenderOptions& o) {
  const int n = r.n_frames();
  std::vector<int> out;
  if (!o.frames.empty()) {
    for (int k : o.frames) {
      if (k < 0 || k >= n)
        throw std::runtime_error("frame " + std::to_string(k) + " out of range (the run has " + std::to_string(n) +
                                 " frames, 0.." + std::to_string(n - 1) + ")");
      if (std::find(out.begin(), out.end(), k) == out.end()) out.push_back(k);
    }
    return out;
  }
  if (o.every < 1) throw std::runtime_error("every must be at least 1 (--every N)");
  for (int k = 0; k < n; k += o.every) out.push_back(k);
  return out;
}

void check_options(const RenderOptions& o) {
  if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
    throw std::runtime_error("size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                             " out of range (16..8192 pixels each way)");
  if (o.out_subdir.empty() || o.out_subdir.find('/') != std::string::npos || o.out_subdir == "." ||
      o.out_subdir == "..")
    throw std::runtime_error("output subfolder \"" + o.out_subdir + "\" must be a plain name");
  if (o.multisamples < 0 || o.multisamples > 16) throw std::runtime_error("multisamples must be 0..16");
  if (o.movie_fps < 1 || o.movie_fps > 240) throw std::runtime_error("movie_fps must be 1..240");
  if (!(o.tension_max >= 0) || !std::isfinite(o.tension_max)) throw std::runtime_error("tension_max must be >= 0 N");
  // Unknown view names throw here, before any work.
  view_direction(BarrierAxes{}, o.view);
}

std::string scene_title(const RunReader& r, const std::string& dir) {
  if (r.has_attr("scene_path")) {
    const std::string p = r.attr("scene_path");
    if (!p.empty()) return fs::path(p).stem().string();
  }
  return fs::path(dir).filename().string();
}

// What the streaming pass learns: the peak force and the camera.
struct Survey {
  double peak_force = 0;  // [N]
  CameraPose camera;
};

// Reads every frame once (one at a time): the peak force over all drawn segments (for the
// colour scale) and everything the frames show (for the camera): nodes, and boulders while
// they are in the scene (see BoulderPresence). Points absurdly far out (an unstable run)
// are left out.
Survey survey(const RunReader& r, const std::vector<int>& frames, const std::string& view, int w, int h,
              bool need_peak) {
  // The scene keeps clear of the title (top) and of the legend (right).
  ScreenArea area;
  area.x1 = 2 * (legend_left(w, h) - 0.03) - 1;
  Survey s;
  std::vector<Vec3> x;
  r.positions(0, x);
  const std::vector<Vec3> b0 = r.body_position(0);
  std::vector<double> radius;
  for (const auto& b : r.body_shapes()) {
    double rad = b.radius;
    for (const Vec3& v : b.vertices) rad = std::max(rad, v.norm());
    radius.push_back(rad);
  }
  // The barrier's plane: the ring nets' nodes, else every node but the anchors.
  std::vector<int> net;
  {
    const auto seg = r.segments();
    const auto kind = r.segment_kind_name();
    std::vector<char> in(x.size(), 0);
    for (size_t i = 0; i < seg.size() && i < kind.size(); ++i)
      if (kind[i] == "ring_net")
        for (int n : seg[i])
          if (n >= 0 && n < static_cast<int>(x.size())) in[static_cast<size_t>(n)] = 1;
    if (std::count(in.begin(), in.end(), 1) < 3) {
      std::fill(in.begin(), in.end(), 1);
      for (int n : r.anchor_nodes())
        if (n >= 0 && n < static_cast<int>(x.size())) in[static_cast<size_t>(n)] = 0;
    }
    for (size_t i = 0; i < in.size(); ++i)
      if (in[i]) net.push_back(static_cast<int>(i));
  }
  const BarrierAxes axes = barrier_axes(x, b0, net);
  CameraFit fit(axes, view_direction(axes, view));
  const double reach = 20 * axes.size;
  auto near = [&](const Vec3& p) { return p.allFinite() && (p - axes.centre).norm() < reach; };
  const BoulderPresence presence(x, b0);

  // The camera sees every frame of the run (every stride-th of a very long one) plus the
  // selected ones: key frames and a movie of the same run get the same camera.
  const int stride = std::max(1, r.n_frames() / 2000 + (r.n_frames() % 2000 != 0 ? 1 : 0));
  std::vector<char> selected(static_cast<size_t>(r.n_frames()), 0);
  for (int k = 0; k < r.n_frames(); k += stride) selected[static_cast<size_t>(k)] = 1;
  for (int k : frames) selected[static_cast<size_t>(k)] = 1;
  std::vector<float> f;
  const bool has_segments = r.n_segments() > 0 || r.n_bars() > 0;
  for (int k = 0; k < r.n_frames(); ++k) {
    if (need_peak && has_segments) {
      r.segment_force(k, f);
      for (float v : f)
        if (std::isfinite(v)) s.peak_force = std::max(s.peak_force, static_cast<double>(v));
    }
    if (!selected[static_cast<size_t>(k)]) continue;
    r.positions(k, x);
    for (const Vec3& p : x)
      if (near(p)) fit.add(p);
    const auto b = r.body_position(k);
    for (size_t i = 0; i < b.size(); ++i)
      if (near(b[i]) && presence.in_scene(i, b[i])) fit.add(b[i], i < radius.size() ? radius[i] : 0);
  }
  s.camera = fit.solve(w, h, area);
  return s;
}

void place_camera(vtkCamera* cam, const CameraPose& p) {
  cam->SetPosition(p.position.data());
  cam->SetFocalPoint(p.focal.data());
  cam->SetViewUp(p.up.data());
  cam->SetParallelProjection(p.parallel);
  cam->SetParallelScale(p.parallel_scale);
  cam->SetViewAngle(p.view_angle);
  cam->SetWindowCenter(p.window_center[0], p.window_center[1]);
  cam->SetClippingRange(p.clip[0], p.clip[1]);
}

}  // namespace

void parse_size(const std::string& text, int& width, int& height) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  // The offscreen renderer's buffers (4 samples per pixel) grow with the area: above about
  // 8 megapixels it may run out of memory and abort, so larger frames are refused here.
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 16 || h < 16 ||
      w > 8192 || h > 8192 || static_cast<long>(w) * h > 3840L * 2160L)
    throw std::runtime_error("bad size \"" + text +
                             "\": expected WxH, e.g. 1280x720 (16..8192 each, at most 3840x2160 = 8.3 megapixels "
                             "in all: larger frames need more memory than offscreen rendering can count on)");
  width = w;
  height = h;
}

RenderResult render_run(const std::string& run_dir, const RenderOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  check_options(o);
  const std::unique_ptr<RunReader> run = open_run(run_dir);
  const std::vector<int> frames = select_frames(*run, o);
  if (o.movie && find_program("ffmpeg").empty())
    throw std::runtime_error(
        "--movie needs ffmpeg, which is not on PATH: install ffmpeg "
        "(apt-get install ffmpeg)");

  const Survey sv = survey(*run, frames, o.view, o.width, o.height, o.tension_max <= 0);
  SceneLook look;
  look.tension_max_kN = o.tension_max > 0 ? o.tension_max / 1000 : nice_ceil(sv.peak_force / 1000);
  look.view_height = sv.camera.view_height;
  look.width = o.width;
  look.height = o.height;
  look.title = scene_title(*run, run_dir);
  look.view = o.view;

  // GL before any output, so a machine without EGL leaves nothing behind.
  EglContext gl;
  RenderResult result;
  {
    auto window = make_render_window(gl, o.width, o.height, o.multisamples);
    vtkNew<vtkRenderer> ren;
    window->AddRenderer(ren);
    ren->GradientBackgroundOn();
    ren->SetBackground(0.80, 0.83, 0.87);   // bottom
    ren->SetBackground2(0.98, 0.98, 0.99);  // top
    // Two lights: a key light above and to the right of the camera, and a dimmer one at
    // the camera that fills the shadows (more lights cost fill rate on a software renderer).
    vtkNew<vtkLight> key, fill;
    key->SetLightTypeToCameraLight();
    key->SetPosition(0.6, 1.0, 1.2);
    key->SetFocalPoint(0, 0, 0);
    key->SetIntensity(0.75);
    fill->SetLightTypeToHeadlight();
    fill->SetIntensity(0.45);
    ren->AddLight(key);
    ren->AddLight(fill);
    RunScene scene(*run, ren, look);
    place_camera(ren->GetActiveCamera(), sv.camera);

    // Frames are read back as RGBA and compressed on a worker thread (declared after the
    // folder: on failure it stops writing before the folder is removed).
    StagedFolder out(run_dir, o.out_subdir);
    std::vector<unsigned char> rgba;
    PngWriterThread png(o.width, o.height, /*compression_level=*/2);
    for (int k : frames) {
      scene.update(k);
      window->Render();
      read_frame(window, rgba);
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.png", k);
      png.submit(rgba, (fs::path(out.staging()) / name).string());
      result.files.push_back(out.final_file(name));
    }
    png.finish();
    out.commit();
    result.frames_written = static_cast<int>(result.files.size());
    // The scene's GL resources go while the context is still current.
    window->Finalize();
  }
  if (o.movie) encode_movie(result.files, (fs::path(run_dir) / "movie.mp4").string(), o.movie_fps);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace nf::viz
