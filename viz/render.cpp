// render_run: checks, the frames to show (explicit, the impact windows or the whole run, a
// movie's clock), one streaming pass for the colour scale and the camera, then one pipeline
// rendering frame after frame into a staged frames folder. See render.h.
#include "render.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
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
#include "scene/reader.h"
#include "timeline.h"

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

std::vector<int> explicit_frames(const RunReader& r, const std::vector<int>& frames) {
  const int n = r.n_frames();
  std::vector<int> out;
  for (int k : frames) {
    if (k < 0 || k >= n)
      throw std::runtime_error("frame " + std::to_string(k) + " out of range (the run has " + std::to_string(n) +
                               " frames, 0.." + std::to_string(n - 1) + ")");
    if (std::find(out.begin(), out.end(), k) == out.end()) out.push_back(k);
  }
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
  if (o.every < 1) throw std::runtime_error("every must be at least 1 (--every N)");
  if (o.window != "auto" && o.window != "impact" && o.window != "all")
    throw std::runtime_error("unknown window \"" + o.window + "\" (expected impact or all)");
  if (!(o.slow_motion >= 0) || !std::isfinite(o.slow_motion) || o.slow_motion > 1e6)
    throw std::runtime_error("slow motion factor must be > 0 (0: automatic)");
  if (o.movie && o.every != 1 && o.frames.empty())
    throw std::runtime_error(
        "--every does not apply to a movie: its frames follow its clock (--slow, the real-time factor)");
  // Unknown view names throw here, before any work.
  view_direction(BarrierAxes{}, o.view);
}

// The scene's gravity (solver.gravity in the scene text run.h5 keeps): the world's down.
Vec3 scene_down(const RunReader& r) {
  const Vec3 fallback(0, 0, -1);
  if (!r.has_attr("scene_text")) return fallback;
  try {
    const SceneDoc doc = SceneDoc::parse(r.attr("scene_text"), "scene_text");
    Diagnostics diag;
    Table root = doc.root(&diag);
    Table solver = root.table("solver");
    const Vec3 g = solver.present() ? solver.vec3("gravity", Vec3(0, 0, -9.81)) : Vec3(0, 0, -9.81);
    return g.allFinite() && g.norm() > 0 ? Vec3(g.normalized()) : fallback;
  } catch (const std::exception&) {
    return fallback;
  }
}

// Where the barrier stands out of its ground or rock face: its posts' base-to-head
// direction, else from its anchors to its other nodes; zero when neither says.
Vec3 outward_of(const RunReader& r, const std::vector<Vec3>& x) {
  Vec3 d = Vec3::Zero();
  const int n = static_cast<int>(x.size());
  for (const auto& p : r.post_nodes())
    if (p[0] >= 0 && p[0] < n && p[1] >= 0 && p[1] < n) d += (x[p[0]] - x[p[1]]).normalized();
  if (d.norm() > 1e-9) return d.normalized();
  const auto anchors = r.anchor_nodes();
  std::vector<char> is_anchor(x.size(), 0);
  Vec3 ca = Vec3::Zero(), cn = Vec3::Zero();
  int na = 0;
  for (int a : anchors)
    if (a >= 0 && a < n) is_anchor[a] = 1, ca += x[a], ++na;
  const int nn = n - na;
  if (na == 0 || nn <= 0) return Vec3::Zero();
  for (int i = 0; i < n; ++i)
    if (!is_anchor[i]) cn += x[i];
  d = cn / nn - ca / na;
  Vec3 lo = x[0], hi = x[0];
  for (const Vec3& p : x) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return d.norm() > 0.05 * (hi - lo).norm() ? Vec3(d.normalized()) : Vec3(Vec3::Zero());
}

std::string scene_title(const RunReader& r, const std::string& dir) {
  if (r.has_attr("scene_path")) {
    const std::string p = r.attr("scene_path");
    if (!p.empty()) return fs::path(p).stem().string();
  }
  return fs::path(dir).filename().string();
}

// What the streaming pass learns: the segments' peak forces and the camera.
struct Survey {
  std::vector<float> segment_peak;  // (n_seg) [N] each segment's peak over the scale's frames
  CameraPose camera;
};

// Reads every frame once (one at a time): each drawn segment's peak force over the scale's
// frames (scale_frame[k]: for the colour scale) and everything the frames show (for the
// camera): nodes, and boulders while they are in the scene (see BoulderPresence). Points
// absurdly far out (an unstable run) are left out.
Survey survey(const RunReader& r, const std::vector<int>& frames, const std::vector<char>& scale_frame,
              const std::string& view, int w, int h, bool need_forces, bool two_line_stamp, RenderProgress* progress,
              int stages, std::chrono::steady_clock::time_point t0) {
  // The scene keeps clear of the title and time stamp (top; a stamp of two lines takes
  // more) and of the legend (right).
  ScreenArea area;
  area.x1 = 2 * (legend_left(w, h) - 0.03) - 1;
  if (two_line_stamp) area.y1 = 0.67;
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
  const BarrierAxes axes = barrier_axes(x, b0, net, scene_down(r), x.empty() ? Vec3(Vec3::Zero()) : outward_of(r, x));
  CameraFit fit(axes, view_direction(axes, view));
  const double reach = 20 * axes.size;
  auto near = [&](const Vec3& p) { return p.allFinite() && (p - axes.centre).norm() < reach; };
  const BoulderPresence presence(x, b0);

  // The camera sees every frame of the run (every stride-th of a very long one) plus the
  // selected ones: key frames and a movie of the same run get the same camera.
  const int n_frames = r.n_frames();
  const int stride = std::max(1, n_frames / 2000 + (n_frames % 2000 != 0 ? 1 : 0));
  std::vector<char> selected(static_cast<size_t>(n_frames), 0);
  for (int k = 0; k < n_frames; k += stride) selected[static_cast<size_t>(k)] = 1;
  for (int k : frames) selected[static_cast<size_t>(k)] = 1;
  std::vector<float> f, seg_peak;
  const bool has_segments = r.n_segments() > 0 || r.n_bars() > 0;
  if (progress) progress->stage_start("reading", 1, stages, n_frames);
  for (int k = 0; k < n_frames; ++k) {
    if (progress) progress->update(k, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (need_forces && has_segments && scale_frame[static_cast<size_t>(k)]) {
      r.segment_force(k, f);
      if (seg_peak.size() < f.size()) seg_peak.resize(f.size(), 0.f);
      for (size_t i = 0; i < f.size(); ++i)
        if (std::isfinite(f[i])) seg_peak[i] = std::max(seg_peak[i], f[i]);
    }
    if (!selected[static_cast<size_t>(k)]) continue;
    r.positions(k, x);
    for (const Vec3& p : x)
      if (near(p)) fit.add(p);
    const auto b = r.body_position(k);
    for (size_t i = 0; i < b.size(); ++i)
      if (near(b[i]) && presence.in_scene(i, b[i])) fit.add(b[i], i < radius.size() ? radius[i] : 0);
  }
  s.segment_peak = std::move(seg_peak);
  s.camera = fit.solve(w, h, area);
  if (progress) progress->stage_end(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return s;
}

// "50", "2.5", "187": a force in kN as the legend says it.
std::string kN_text(double newton) {
  char buf[32];
  const double v = newton / 1000;
  std::snprintf(buf, sizeof buf, v >= 100 ? "%.0f" : "%.3g", v);
  return buf;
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

ColourScale colour_scale(std::vector<float> peaks, bool from_impact, double given_top_N) {
  ColourScale c;
  c.from_impact = from_impact;
  peaks.erase(std::remove_if(peaks.begin(), peaks.end(), [](float v) { return !std::isfinite(v); }), peaks.end());
  if (!peaks.empty()) {
    c.peak_N = *std::max_element(peaks.begin(), peaks.end());
    const size_t q = static_cast<size_t>(std::ceil(0.95 * static_cast<double>(peaks.size())) - 1);
    std::nth_element(peaks.begin(), peaks.begin() + static_cast<long>(q), peaks.end());
    c.percentile_N = std::max(0.0f, peaks[q]);
  }
  if (given_top_N > 0) {
    c.given = true;
    c.top_N = given_top_N;
    c.text = "colour: 0-" + kN_text(c.top_N) + " kN (a set scale)";
    return c;
  }
  c.top_N = 1000 * nice_ceil(c.percentile_N / 1000);
  c.text = "colour: 0-" + kN_text(c.top_N) + " kN, 95 % of the elements peak below\npeak of " +
           (from_impact ? "the impact " : "the run ") + kN_text(c.peak_N) + " kN" +
           (c.peak_N > c.top_N ? ", red: above the scale" : "");
  return c;
}

RenderResult render_run(const std::string& run_dir, const RenderOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  check_options(o);
  const std::unique_ptr<RunReader> run = open_run(run_dir);
  const std::vector<double> times = run->frame_times();
  const std::vector<TimeWindow> impacts = impact_windows(*run, run_dir);

  // The frames to render and, for a movie, its clock.
  RenderResult result;
  std::vector<int> frames;
  std::vector<TimeWindow> shown;
  MoviePlan plan;
  if (!o.frames.empty()) {
    frames = explicit_frames(*run, o.frames);
    plan.frames = frames;
  } else {
    const bool impact = o.window == "impact" || (o.window == "auto" && o.movie);
    shown = impact && !impacts.empty() ? impacts : std::vector<TimeWindow>{{times.front(), times.back(), -1, ""}};
    if (o.movie) {
      plan = plan_movie(times, shown, o.movie_fps, o.slow_motion);
      std::set<int> seen;
      for (int k : plan.frames)
        if (seen.insert(k).second) frames.push_back(k);
      result.slow_motion = plan.slow_motion;
    } else {
      frames = frames_in(times, shown, o.every);
    }
    for (const TimeWindow& w : shown) result.window.insert(result.window.end(), {w.t0, w.t1});
  }
  if (frames.empty()) throw std::runtime_error("no frames to render in the window");
  if (o.movie && find_program("ffmpeg").empty())
    throw std::runtime_error(
        "--movie needs ffmpeg, which is not on PATH: install ffmpeg "
        "(apt-get install ffmpeg)");

  // The colour scale comes from the impact windows whatever this render shows, so that key
  // frames, series and movie of one run share it.
  const int stages = o.movie ? 3 : 2;
  std::vector<char> scale_frame(times.size(), impacts.empty() ? 1 : 0);
  for (int k : frames_in(times, impacts)) scale_frame[static_cast<size_t>(k)] = 1;
  // Frames in an impact window say the time from first contact on a second stamp line (a
  // movie its real-time factor): every render of the run leaves room for it, so that they
  // all get one camera.
  const bool two_lines =
      o.movie || std::any_of(impacts.begin(), impacts.end(), [](const TimeWindow& w) { return w.t_contact >= 0; });
  const Survey sv = survey(*run, frames, scale_frame, o.view, o.width, o.height, o.tension_max <= 0, two_lines,
                           o.progress, stages, t0);
  result.scale = colour_scale(sv.segment_peak, !impacts.empty(), o.tension_max);
  result.camera = sv.camera;
  SceneLook look;
  look.tension_max_kN = result.scale.top_N / 1000;
  look.scale_note = result.scale.text;
  look.view_height = sv.camera.view_height;
  look.width = o.width;
  look.height = o.height;
  look.title = scene_title(*run, run_dir);
  look.view = o.view;

  // What each frame's stamp adds: the time from the block's first contact, and in a movie
  // its real-time factor.
  auto note = [&](int k) {
    std::string s;
    const double t = times[static_cast<size_t>(k)];
    for (const TimeWindow& w : impacts)
      if (w.t_contact >= 0 && t >= w.t0 - 1e-9 && t <= w.t1 + 1e-9) {
        char buf[64];
        const double dt = t - w.t_contact;
        std::snprintf(buf, sizeof buf, "first contact %s %.0f ms", dt < 0 ? "-" : "+", std::abs(dt) * 1e3);
        s = buf;
      }
    if (o.movie && result.slow_motion > 0) s += (s.empty() ? "" : "    ") + playback_text(result.slow_motion);
    return s;
  };

  // GL before any output, so a machine without EGL leaves nothing behind.
  EglContext gl;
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
    if (o.progress) o.progress->stage_start("frames", 2, stages, static_cast<int>(frames.size()));
    for (int k : frames) {
      if (o.progress) o.progress->update(static_cast<int>(result.files.size()), wall());
      scene.update(k, note(k));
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
    if (o.progress) o.progress->stage_end(wall());
    // The scene's GL resources go while the context is still current.
    window->Finalize();
  }
  if (o.movie) {
    if (o.progress) {
      o.progress->stage_start("movie", 3, stages, 1);
      o.progress->update(0, wall());
    }
    // The movie's sequence: the rendered file of each movie frame's run frame.
    std::map<int, size_t> file_of;
    for (size_t i = 0; i < frames.size(); ++i) file_of[frames[i]] = i;
    std::vector<std::string> sequence;
    for (int k : plan.frames) sequence.push_back(result.files[file_of.at(k)]);
    encode_movie(sequence, (fs::path(run_dir) / "movie.mp4").string(), o.movie_fps);
    result.movie_seconds = static_cast<double>(sequence.size()) / o.movie_fps;
    if (o.progress) o.progress->stage_end(wall());
  }
  result.seconds = wall();
  return result;
}

}  // namespace nf::viz
