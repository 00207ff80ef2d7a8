// The netfall command: parse the arguments, call the core, print. Nothing else lives here.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "certify.h"
#include "export.h"
#include "compare.h"
#include "study.h"
#include "model/builder.h"
#include "netfall/version.h"
#include "procedures/runner.h"
#include "io/run_file.h"
#include "io/run_folder.h"
#include "progress.h"
#include "signals.h"
#include "scene/reader.h"
#include "model/stable_dt.h"

namespace {

// Exit codes: 0 done, 1 invalid scene, 2 usage, 3 run unstable, 4 files.
constexpr int kExitScene = 1, kExitUnstable = 3, kExitFiles = 4;

int cmd_check(const std::string& scene, const std::vector<std::string>& sets) {
  try {
    const nf::Model m = nf::load_model(scene, sets);
    if (const std::string e = nf::run_size_error(m); !e.empty()) {
      std::fprintf(stderr, "%s\n", e.c_str());
      return kExitScene;
    }
    std::printf(
        "%s: ok: %d nodes, %d bars, %d cables, %d anchors, %d boulders, %d sensors, %zu phases; "
        "dt = %.4g s, critical dt = %.4g s\n",
        scene.c_str(), m.nodes.size(), m.bars.size(), static_cast<int>(m.cables.size()), m.anchors.size(),
        m.bodies.size(), m.sensors.size(), m.phases.size(), m.dt, m.dt_critical);
    if (m.sliding.step_limited > 0)
      std::printf("%d sliding segments may not drain as far as min_segment_ratio allows: the step's bound holds them\n",
                  m.sliding.step_limited);
    if (m.mass_scaling.target_dt > 0)
      std::printf("mass scaling to %.4g s: %.4g kg added (%.3g %% of the nodes' mass) on %d nodes\n",
                  m.mass_scaling.target_dt, m.mass_scaling.added_kg, 100 * m.mass_scaling.added_rel,
                  m.mass_scaling.nodes);
    return 0;
  } catch (const nf::SceneError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return e.unreadable ? kExitFiles : kExitScene;
  }
}

int cmd_run(const std::string& scene, std::string out, const std::vector<std::string>& sets, bool force, bool quiet,
            bool profile) {
  nf::Model m;
  try {
    m = nf::load_model(scene, sets);
  } catch (const nf::SceneError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return e.unreadable ? kExitFiles : kExitScene;
  }
  if (const std::string e = nf::run_size_error(m); !e.empty()) {
    std::fprintf(stderr, "%s\n", e.c_str());
    return kExitScene;
  }
  if (out.empty()) out = (std::filesystem::path("runs") / std::filesystem::path(scene).stem()).string();
  nf::RunResult r;
  nf::app::StopOnSignals stop;
  try {
    const nf::FolderLock lock = nf::lock_run_folder(out);
    nf::prepare_run_folder(out, force, nf::estimate_run_bytes(m));
    nf::app::TerminalProgress progress(quiet, m);
    nf::RunOptions opt;
    opt.out_dir = out;
    opt.profile = profile;
    opt.progress = &progress;
    opt.stop_signal = stop.flag();
    r = nf::run(m, opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "netfall run: %s\n", e.what());
    return kExitFiles;
  }
  if (stop.signal() != 0) {
    std::fprintf(stderr, "netfall run: %s; the frames so far and summary.json (status \"stopped\") are in %s/\n",
                 r.message.c_str(), out.c_str());
    return stop.exit_code();
  }
  const auto& j = r.summary;
  if (profile && j.contains("profile")) {
    std::fprintf(stderr, "stage          share   seconds\n");
    for (auto it = j["profile"].begin(); it != j["profile"].end(); ++it)
      std::fprintf(stderr, "%-14s %5.1f%%  %.3f\n", it.key().c_str(), 100 * it.value()["share"].get<double>(),
                   it.value()["seconds"].get<double>());
  }
  if (r.unstable) {
    std::fprintf(stderr, "netfall run: %s\nnetfall run: the frames written so far are in %s/run.h5\n",
                 r.message.c_str(), out.c_str());
    return kExitUnstable;
  }
  if (!r.completed) {  // a launch into the barrier
    std::fprintf(stderr, "netfall run: %s; the frames so far and summary.json (status \"stopped\") are in %s/\n",
                 r.message.c_str(), out.c_str());
    return kExitScene;
  }
  // Where the physics left the models' range (ruptures, stroke, block through): always said.
  if (j.contains("warnings"))
    for (const auto& w : j["warnings"])
      std::fprintf(stderr, "netfall run: warning: %s\n", w.get<std::string>().c_str());
  if (!quiet)
    std::printf(
        "%s: %lld steps, %.4g s simulated in %.3f s (time factor %.3g), energy balance error %.3g %%\n"
        "results in %s/ (run.h5, run.xdmf, summary.json)\n",
        scene.c_str(), static_cast<long long>(j["steps"].get<int64_t>()), j["simulated_s"].get<double>(),
        j["wall_s"].get<double>(), j["time_factor"].get<double>(), 100 * j["energy"]["balance_error_rel"].get<double>(),
        out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"netfall: flexible rockfall barrier workbench"};
  app.set_version_flag("--version", std::string(nf::kVersion) + " (" + nf::kRevision + ")");
  app.require_subcommand(1);
  // --help shows every option's default (subcommands inherit the setting).
  app.option_defaults()->always_capture_default();

  std::string scene, out;
  std::vector<std::string> sets;
  bool force = false, quiet = false, profile = false;

  CLI::App* run = app.add_subcommand("run", "run a scene's phases into a run folder");
  run->add_option("scene", scene, "scene file (TOML)")->required();
  run->add_option("--out", out, "run folder (default: runs/<scene name>)");
  run->add_option("--set", sets, "override a scene value: key.path=value (repeatable)");
  run->add_flag("--force", force, "overwrite an existing run folder");
  run->add_flag("--quiet", quiet, "no progress output");
  run->add_flag("--profile", profile, "time each stage of the step loop");

  CLI::App* check = app.add_subcommand("check", "validate a scene");
  check->add_option("scene", scene, "scene file (TOML)")->required();
  check->add_option("--set", sets, "override a scene value: key.path=value (repeatable)");

  std::string dir, view = "iso", size = "1280x720", test, window;
  int every = 1;
  bool movie = false;
  double energy = 0, slow = 0;
  CLI::App* render = app.add_subcommand("render", "render a run folder's frames offscreen");
  render->add_option("dir", dir, "run folder")->required();
  render
      ->add_option("--view", view,
                   "camera, gravity down the page: front (facing the barrier, horizontal), side (along the "
                   "barrier), top (from above), iso (from the impact side, raised: into the bag)")
      ->check(CLI::IsMember({"front", "side", "top", "iso"}));
  render->add_option("--every", every, "every N-th frame (not with --movie)")->check(CLI::PositiveNumber);
  render->add_option("--size", size, "image size WxH");
  render->add_flag("--movie", movie, "also write movie.mp4 (ffmpeg), every frame time-stamped");
  render
      ->add_option("--window", window,
                   "which frames: impact (each launch from just before the block's first contact to a quarter of "
                   "the braking time after it ends) or all (the whole run); default: impact with --movie, else all")
      ->check(CLI::IsMember({"impact", "all"}));
  render
      ->add_option("--slow", slow,
                   "the movie's slow-motion factor (20: 1 s of movie shows 50 ms); default 0: about 12 s of "
                   "movie, at most one run frame per movie frame (20 at 500 frames/s), rounded down to 1, 2, 2.5, "
                   "5 x 10^k")
      ->check(CLI::NonNegativeNumber);
  render->add_flag("--quiet", quiet, "no progress output and no summary lines");

  CLI::App* recover =
      app.add_subcommand("recover", "make a killed run's folder readable: run.h5 for every HDF5 tool, summary.json");
  recover->add_option("dir", dir, "run folder")->required();
  CLI::App* report = app.add_subcommand("report", "write dossier.html and dossier.pdf from a run folder");
  report->add_option("dir", dir, "run folder")->required();
  report->add_option("--test", test, "MEL or SEL (default: from the run)");
  std::string sensitivity;
  report
      ->add_option("--sensitivity", sensitivity,
                   "sensitivity.json of `netfall study sensitivity` on the run's scene "
                   "file: its table goes in the dossier")
      ->check(CLI::ExistingFile);

  CLI::App* certify = app.add_subcommand("certify", "run a MEL or SEL protocol, render key frames, write the dossiers");
  certify
      ->add_option("scene", scene,
                   "scene file (TOML): its [test] table, or else the launch of its first impact phase and the "
                   "settings of the equilibrium phases around it")
      ->required();
  certify->add_option("--test", test, "MEL or SEL")->required()->check(CLI::IsMember({"MEL", "SEL"}));
  certify->add_option("--energy", energy, "launch energy [J] (default: the scene's)")->check(CLI::PositiveNumber);
  certify->add_option("--out", out, "run folder (default: runs/<scene>_<test>)");
  certify->add_option("--set", sets, "override a scene value: key.path=value (repeatable)");
  certify->add_flag("--force", force, "overwrite an existing run folder");
  certify->add_flag("--quiet", quiet, "no progress output");
  certify->add_flag("--movie", movie, "also write movie.mp4");
  certify
      ->add_option("--sensitivity", sensitivity,
                   "sensitivity.json of `netfall study sensitivity` on the scene: its "
                   "table goes in the dossier")
      ->check(CLI::ExistingFile);

  std::vector<std::string> only;
  CLI::App* study = app.add_subcommand("study", "numerical studies of a scene");
  study->require_subcommand(1);
  CLI::App* accuracy = study->add_subcommand("accuracy",
                                             "error against wall time over time step, mass scaling, "
                                             "sliding tolerance and ring law settings, and the "
                                             "round-off floor");
  // The options every study takes: the scene, its folder, overrides, a selection.
  auto study_options = [&](CLI::App* s, const std::string& folder, const std::string& only_what) {
    s->add_option("scene", scene, "scene file (TOML)")->required();
    s->add_option("--out", out, "study folder (default: runs/<scene>_" + folder + ")");
    s->add_option("--set", sets, "override a scene value for every run (repeatable)");
    s->add_option("--only", only, only_what);
    s->add_flag("--force", force, "overwrite an existing study folder");
    s->add_flag("--quiet", quiet, "no progress output");
  };
  study_options(accuracy, "accuracy",
                "run only this group besides the reference (repeatable): dt, \"mass scaling\", "
                "\"sliding solver\", \"ring law\", round-off");
  bool recompute = false;
  accuracy->add_flag("--recompute", recompute, "no runs: read DIR/accuracy.json, compute its errors again, rewrite");
  int replicates = 1;
  accuracy
      ->add_option("--replicates", replicates,
                   "runs per setting, the r-th with its free nodes moved r x 1e-12 m: the band of their "
                   "largest error (default 1)")
      ->check(CLI::Range(1, 100));

  CLI::App* sens_study = study->add_subcommand("sensitivity",
                                               "the scene run once per [[sensitivity]] entry "
                                               "(an assumption the other way) against itself as "
                                               "it stands");
  study_options(sens_study, "sensitivity", "run only this [[sensitivity]] entry besides the scene (repeatable)");

  std::vector<std::string> compare_dirs;
  std::string compare_out;
  CLI::App* compare = app.add_subcommand("compare",
                                         "headline results of run folders side by side, and an HTML page "
                                         "with their time histories overlaid");
  compare->add_option("dirs", compare_dirs, "run folders (at least two; differences are to the first)")->required();
  compare->add_option("--out", compare_out, "HTML page, or a folder for FOLDER/compare.html (default: ./compare.html)");

  bool csv = false, vtk = false;
  CLI::App* exp = app.add_subcommand("export", "a run folder's data for tools that do not read HDF5: CSV, VTK");
  exp->add_option("dir", dir, "run folder")->required();
  exp->add_flag("--csv", csv, "time histories as tidy CSV files: sensors, devices, anchors, energy, phases");
  exp->add_flag("--vtk", vtk, "the frames as a ParaView .pvd series of .vtp files");
  exp->add_option("--every", every, "with --vtk: every N-th frame (and the last)")->check(CLI::PositiveNumber);
  exp->add_option("--out", out, "folder for the files (default: DIR/export)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every other command-line mistake is a usage error (2),
    // whatever CLI11's own code for it.
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  if (*check) return cmd_check(scene, sets);
  if (*run) return cmd_run(scene, out, sets, force, quiet, profile);
  if (*render) return nf::app::cmd_render(dir, view, every, size, movie, window, slow, quiet);
  if (*report) return nf::app::cmd_report(dir, test, sensitivity);
  if (*recover) return nf::app::cmd_recover(dir);
  if (*exp) return nf::app::cmd_export(dir, csv, vtk, every, out);
  if (*accuracy) return nf::app::cmd_study_accuracy(scene, out, sets, only, force, quiet, recompute, replicates);
  if (*sens_study) return nf::app::cmd_study_sensitivity(scene, out, sets, only, force, quiet);
  if (*certify) return nf::app::cmd_certify(scene, test, energy, out, sets, force, quiet, movie, sensitivity);
  if (*compare) return nf::app::cmd_compare(compare_dirs, compare_out);
  return 2;
}
