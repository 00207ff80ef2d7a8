#include "certify.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "io/json_file.h"
#include "io/recover.h"
#include "io/run_file.h"
#include "io/run_folder.h"
#include "io/xdmf.h"
#include "model/builder.h"
#include "procedures/runner.h"
#include "progress.h"
#include "signals.h"
#include "reports/report.h"
#include "scene/reader.h"
#include "viz/render.h"
#include "viz/timeline.h"

namespace nf::app {

namespace fs = std::filesystem;

namespace {

// The folder's lock when the folder exists (a missing one is render's and report's to say).
std::optional<FolderLock> lock_existing(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return std::nullopt;
  return std::optional<FolderLock>(std::in_place, dir);
}

}  // namespace

int cmd_render(const std::string& dir, const std::string& view, int every, const std::string& size, bool movie,
               const std::string& window, double slow, bool quiet) {
  viz::RenderOptions o;
  try {
    viz::parse_size(size, o.width, o.height);
  } catch (const std::exception& e) {  // a command-line mistake
    std::fprintf(stderr, "netfall render: %s\n", e.what());
    return 2;
  }
  if (movie && every != 1) {
    std::fprintf(stderr,
                 "netfall render: --every does not apply to --movie: the movie's frames follow its clock "
                 "(--slow, the real-time factor; --window all for the whole run)\n");
    return 2;
  }
  try {
    const auto lock = lock_existing(dir);
    RenderBar bar(quiet);
    o.view = view;
    o.every = every;
    o.movie = movie;
    o.window = window.empty() ? "auto" : window;
    o.slow_motion = slow;
    o.progress = &bar;
    const viz::RenderResult r = viz::render_run(dir, o);
    if (quiet) return 0;
    std::string shown;
    for (size_t i = 0; i + 1 < r.window.size(); i += 2) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%s%.3f-%.3f s", shown.empty() ? "" : ", ", r.window[i], r.window[i + 1]);
      shown += buf;
    }
    std::printf("%d frames (t = %s) in %s/frames/ (%.1f s)\n", r.frames_written, shown.c_str(), dir.c_str(), r.seconds);
    if (movie)
      std::printf("movie %s/movie.mp4: %.1f s, %s\n", dir.c_str(), r.movie_seconds,
                  viz::playback_text(r.slow_motion).c_str());
    std::string scale = r.scale.text;
    for (size_t at; (at = scale.find('\n')) != std::string::npos;) scale.replace(at, 1, "; ");
    std::printf("%s\n", scale.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "netfall render: %s\n", e.what());
    return 4;
  }
}

int cmd_report(const std::string& dir, const std::string& test, const std::string& sensitivity) {
  try {
    const auto lock = lock_existing(dir);
    ReportOptions o;
    o.test = test;
    o.sensitivity = sensitivity;
    const ReportResult r = write_reports(dir, o);
    std::printf("dossier: %s (HTML), %s (PDF, %d pages)\nverdict: %s\n", r.html.c_str(), r.pdf.c_str(), r.pages,
                r.verdict.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "netfall report: %s\n", e.what());
    return 4;
  }
}

int cmd_recover(const std::string& dir) {
  try {
    const FolderLock lock(dir);
    const fs::path h5 = fs::path(dir) / "run.h5", sj = fs::path(dir) / "summary.json";
    if (!fs::exists(h5)) throw std::runtime_error(h5.string() + ": no run file to recover");
    const Recovered rec = recover_run_file(h5.string());
    write_xdmf((fs::path(dir) / "run.xdmf").string(), h5.string());
    const RunReader r(h5.string());
    const bool summary = !fs::exists(sj);
    if (summary) {
      nlohmann::json j;
      j["status"] = "killed";
      // A run.h5 its writer closed was not cut off by a kill: the run ended (on an error such
      // as a full disk) without its summary.json, or the summary was removed since.
      char msg[320];
      std::snprintf(msg, sizeof msg,
                    rec.was_open ? "the run was killed; recovered with its %d whole frames (to t = %.6g s)"
                                 : "the run left no summary.json (its run.h5 was closed: the run ended on an error, "
                                   "or the summary was removed); rebuilt from run.h5 with its %d whole frames (to t "
                                   "= %.6g s)",
                    rec.frames, rec.t_last);
      j["message"] = msg;
      j["simulated_s"] = rec.t_last;
      for (const char* a : {"program_version", "source_revision", "run_id", "scene_hash", "scene_path"})
        if (r.has_attr(a)) j[std::string(a) == "scene_path" ? "scene" : a] = r.attr(a);
      if (r.has_attr("dt")) j["dt"] = r.attr_double("dt");
      nlohmann::json phases = nlohmann::json::array();
      for (const PhaseRecord& p : r.phases())
        phases.push_back(
            {{"name", p.name}, {"type", p.type}, {"t_start", p.t_start}, {"t_end", p.t_end}, {"steps", p.steps}});
      j["phases"] = phases;
      write_json_atomic(sj.string(), j);
    }
    std::printf("%s: %s, %d whole frames to t = %.6g s, %d sensor rows%s\n", h5.string().c_str(),
                rec.was_open ? "recovered (it was still marked open by its killed writer)" : "already readable",
                rec.frames, rec.t_last, rec.samples,
                summary ? "; summary.json written (status \"killed\")" : "; summary.json kept");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "netfall recover: %s\n", e.what());
    return 4;
  }
}

namespace {

// Index of the frame nearest to time t [s].
int frame_at(const std::vector<double>& times, double t) {
  int best = 0;
  for (int k = 0; k < static_cast<int>(times.size()); ++k)
    if (std::abs(times[k] - t) < std::abs(times[best] - t)) best = k;
  return best;
}

// A scene written for plain runs ([[phase]] tables, no [test]): the protocol takes its launch
// from the first impact phase and its relaxation settings from the equilibrium phases
// around it, so the certified barrier is the one the scene describes. False: no impact.
bool test_from_phases(SceneDoc& doc, bool quiet) {
  // The phases' names and types through the scene reader (validation comes later, with
  // the whole document); the values copied stay TOML text (value_text).
  int impact = -1, eq_before = -1, eq_after = -1;
  std::string impact_name;
  {
    Diagnostics scratch;
    Table root = doc.root(&scratch);
    std::vector<Table> phases = root.tables("phase");
    for (int k = 0; k < static_cast<int>(phases.size()); ++k) {
      const std::string type = phases[k].string("type", "dynamic");
      if (type == "impact" && impact < 0) impact = k, impact_name = phases[k].string("name", "");
      if (type == "equilibrium") {
        if (impact < 0 && eq_before < 0) eq_before = k;
        if (impact >= 0 && eq_after < 0) eq_after = k;
      }
    }
  }
  if (impact < 0) return false;
  auto copy = [&](int k, const char* from, const char* to) {
    if (k < 0) return;
    const std::string v = doc.value_text("phase." + std::to_string(k) + "." + from);
    if (!v.empty()) doc.apply_override(std::string("test.") + to + "=" + v);
  };
  for (const char* key :
       {"boulder", "target", "direction", "position", "speed", "energy", "velocity", "gap", "stop_speed"})
    copy(impact, key, key);
  copy(impact, "duration", "impact_time");
  copy(eq_before, "duration", "equilibrium_time");
  for (const char* key : {"damping", "residual_tol", "kinetic_damping", "step_ratio"}) copy(eq_before, key, key);
  copy(eq_after, "duration", "hold_time");
  copy(eq_after, "duration", "removal_time");
  if (!quiet)
    std::printf("no [test] table: the launch comes from phase '%s'%s\n", impact_name.c_str(),
                eq_before >= 0 ? ", the relaxation settings from the equilibrium before it" : "");
  return true;
}

}  // namespace

int cmd_certify(const std::string& scene, const std::string& test, double energy, std::string out,
                const std::vector<std::string>& sets, bool force, bool quiet, bool movie,
                const std::string& sensitivity) {
  Model m;
  try {
    SceneDoc doc = SceneDoc::load(scene);
    for (const std::string& s : sets) doc.apply_override(s);
    Diagnostics diag;
    if (!doc.root(&diag).has("test") && !test_from_phases(doc, quiet)) {
      std::fprintf(stderr,
                   "%s: certify needs a [test] table (boulder, target, direction, energy or speed) or an "
                   "impact [[phase]] to take them from\n",
                   scene.c_str());
      return 1;
    }
    // The protocol replaces any phases the scene lists for plain runs.
    doc.erase("phase");
    doc.apply_override("test.protocol=\"" + test + "\"");
    if (energy > 0) {
      doc.erase("test.speed");
      char buf[64];
      std::snprintf(buf, sizeof buf, "test.energy=%.17g", energy);
      doc.apply_override(buf);
    }
    m = build_model(doc);
  } catch (const SceneError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return e.unreadable ? 4 : 1;
  }
  if (const std::string e = run_size_error(m); !e.empty()) {
    std::fprintf(stderr, "%s\n", e.c_str());
    return 1;
  }
  if (out.empty()) out = (fs::path("runs") / (fs::path(scene).stem().string() + "_" + test)).string();
  RunResult r;
  StopOnSignals stop;
  std::optional<FolderLock> lock;  // for the run, the key frames and the dossiers
  try {
    lock.emplace(lock_run_folder(out));
    prepare_run_folder(out, force, estimate_run_bytes(m));
    TerminalProgress progress(quiet, m);
    RunOptions opt;
    opt.out_dir = out;
    opt.progress = &progress;
    opt.stop_signal = stop.flag();
    r = run(m, opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "netfall certify: %s\n", e.what());
    return 4;
  }
  if (stop.signal() != 0) {
    std::fprintf(stderr,
                 "netfall certify: %s; the frames so far and summary.json (status \"stopped\") are in %s/ "
                 "(netfall report %s writes a dossier marked incomplete)\n",
                 r.message.c_str(), out.c_str(), out.c_str());
    return stop.exit_code();
  }
  if (!r.unstable && !r.completed) {
    // (a launch into the barrier: nothing to certify)
    std::fprintf(stderr, "netfall certify: %s; summary.json (status \"stopped\") is in %s/\n", r.message.c_str(),
                 out.c_str());
    return 1;
  }
  if (r.unstable) std::fprintf(stderr, "netfall certify: %s (the dossier reports it)\n", r.message.c_str());
  bool failed = false;
  try {
    // Key frames of every launch: first contact, maximum elongation, and the residual state
    // (the end of the hold that follows).
    const RunReader rr(out + "/run.h5");
    const std::vector<double> times = rr.frame_times();
    std::vector<int> keys;
    const auto& phases = r.summary["phases"];
    for (size_t k = 0; k < phases.size(); ++k) {
      if (phases[k]["type"] != "impact") continue;
      // First contact: the impact's first frame at or after it, the frame the dossier shows
      // (the nearest may be the one before the contact).
      if (phases[k]["first_contact_s"].is_number()) {
        const double fc = phases[k]["first_contact_s"];
        for (int f = 0; f < static_cast<int>(times.size()); ++f)
          if (rr.frame_phase(f) == static_cast<int>(k) && times[f] >= fc - 1e-9) {
            keys.push_back(f);
            break;
          }
      }
      keys.push_back(frame_at(times, phases[k]["max_deflection_t"]));
      const auto& after = k + 1 < phases.size() ? phases[k + 1] : phases[k];
      keys.push_back(frame_at(times, after["t_end"]));
    }
    if (keys.empty() && !times.empty()) keys.push_back(static_cast<int>(times.size()) - 1);
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    viz::RenderOptions vo;
    vo.frames = keys;
    vo.out_subdir = "key_frames";  // its own folder: a later `netfall render` series never replaces them
    vo.view = "side";              // along the barrier: the elongation and the pocket read at a glance
    const viz::RenderResult vr = viz::render_run(out, vo);
    if (movie) {
      // The movie of `netfall render --movie`: the impact windows in slow motion.
      viz::RenderOptions mo;
      mo.out_subdir = "movie_frames";
      mo.movie = true;
      viz::render_run(out, mo);
    }
    ReportOptions ro;
    ro.test = test;
    ro.key_frames = vr.files;
    ro.sensitivity = sensitivity;
    const ReportResult rep = write_reports(out, ro);
    std::printf("%s %s: run, %d key frames, dossier in %s/ (dossier.html, dossier.pdf, %d pages)%s\nverdict: %s\n",
                scene.c_str(), test.c_str(), vr.frames_written, out.c_str(), rep.pages, movie ? ", movie.mp4" : "",
                rep.verdict.c_str());
    failed = rep.failed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "netfall certify: %s\n", e.what());
    return 4;
  }
  // 3: unstable; 5: a check of the dossier fails (its verdict is FAIL). A NOT A VALID TEST
  // verdict (every check passes, a test condition does not conform) exits 0: the line says it.
  return r.unstable ? 3 : failed ? 5 : 0;
}

}  // namespace nf::app
