#include "study.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "io/json_file.h"
#include "model/builder.h"
#include "procedures/runner.h"
#include "scene/reader.h"
#include "study_chart.h"
#include "studies/accuracy.h"
#include "studies/sensitivity.h"

namespace nf::app {

namespace {

namespace fs = std::filesystem;

std::string pct(double e) {
  if (!std::isfinite(e)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", 100 * e);
  return b;
}

}  // namespace

int cmd_study_accuracy(const std::string& scene, std::string out, const std::vector<std::string>& sets,
                       const std::vector<std::string>& only, bool force, bool quiet, bool recompute, int replicates) {
  Model base;
  try {
    base = load_model(scene, sets);
  } catch (const SceneError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return e.unreadable ? 4 : 1;
  }
  std::vector<study::Setting> settings =
      study::default_settings(base.dt, base.dt_critical, base.has(kSliding), base.has(kPlasticity));
  if (!only.empty()) {
    std::vector<study::Setting> kept{settings.front()};  // the reference always runs
    for (size_t i = 1; i < settings.size(); ++i)
      for (const std::string& g : only)
        if (settings[i].group == g) kept.push_back(settings[i]);
    if (kept.size() == 1) {
      std::fprintf(stderr,
                   "netfall study accuracy: --only names no group of the sweep (dt, \"mass scaling\", "
                   "\"sliding solver\", \"ring law\", round-off)\n");
      return 2;
    }
    settings = kept;
  }
  if (out.empty()) out = (fs::path("runs") / (fs::path(scene).stem().string() + "_accuracy")).string();
  try {
    std::vector<study::Outcome> rows;
    std::vector<std::string> overrides = sets;  // the study's own, for the JSON
    if (recompute) {
      // The table of an earlier study, its errors and front computed again: no run.
      const nlohmann::json old = read_json((fs::path(out) / "accuracy.json").string());
      rows = study::from_json(old.at("settings"));
      overrides = old.value("overrides", std::vector<std::string>{});
    } else {
      prepare_run_folder(out, force);
      auto on = [&](const study::Outcome& o, int i, int n) {
        if (quiet) return;
        const auto e = o.values.find("elongation_m");
        std::fprintf(stderr, "[%d/%d] %-20s %-10s wall %7.2f s  elongation %s m\n", i + 1, n, o.setting.label.c_str(),
                     o.status.c_str(), o.wall_s, e == o.values.end() ? "-" : std::to_string(e->second).c_str());
      };
      rows = study::run_accuracy(scene, sets, settings, on, replicates);
    }
    // The chart (what can fail) first, under a temporary name; the table and the JSON are
    // written atomically; the chart is renamed into place last.
    const fs::path dir(out), png = dir / "accuracy.png";
    const fs::path png_tmp = dir / (".accuracy.png.tmp-" + std::to_string(getpid()) + ".png");
    report::write_accuracy_chart(rows, "Accuracy against cost: " + fs::path(scene).stem().string(), png_tmp.string());
    write_text_atomic((dir / "accuracy.csv").string(), study::to_csv(rows));
    write_json_atomic((dir / "accuracy.json").string(),
                      {{"scene", scene}, {"overrides", overrides}, {"settings", study::to_json(rows)}});
    fs::rename(png_tmp, png);
    // sensor %: the CFC 60 peaks; raw %: the raw 10 kHz peaks, beside (not in max %)
    // max band: the largest error's range over the setting's replicate runs (--replicates)
    std::printf("%-20s %-14s %-10s %9s %8s %8s %8s %8s %8s %8s %8s %15s  %s\n", "setting", "group", "status",
                "wall [s]", "tf", "elong %", "height %", "sensor %", "raw %", "device %", "max %", "max band %",
                "pareto");
    for (const study::Outcome& o : rows) {
      const std::string band =
          std::isfinite(o.err_max_lo) ? pct(o.err_max_lo) + "-" + pct(o.err_max_hi) : std::string("-");
      std::printf("%-20s %-14s %-10s %9.2f %8.3g %8s %8s %8s %8s %8s %8s %15s  %s\n", o.setting.label.c_str(),
                  o.setting.group.c_str(), o.status.c_str(), o.wall_s, o.time_factor, pct(o.err_elongation).c_str(),
                  pct(o.err_height).c_str(), pct(o.err_sensors).c_str(), pct(o.err_sensors_raw).c_str(),
                  pct(o.err_devices).c_str(), pct(o.err_max).c_str(), band.c_str(), o.pareto ? "*" : "");
    }
    std::printf("results in %s/ (accuracy.csv, accuracy.json, accuracy.png)\n", out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "netfall study accuracy: %s\n", e.what());
    return 4;
  }
  return 0;
}

int cmd_study_sensitivity(const std::string& scene, std::string out, const std::vector<std::string>& sets,
                          const std::vector<std::string>& only, bool force, bool quiet) {
  try {
    const Model base = load_model(scene, sets);
    if (base.sensitivity.empty()) {
      std::fprintf(stderr, "netfall study sensitivity: %s has no [[sensitivity]] entry (README, \"Scene files\")\n",
                   scene.c_str());
      return 2;
    }
  } catch (const SceneError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return e.unreadable ? 4 : 1;
  }
  if (out.empty()) out = (fs::path("runs") / (fs::path(scene).stem().string() + "_sensitivity")).string();
  try {
    prepare_run_folder(out, force);
    auto on = [&](const study::SensitivityRow& r, int i, int n) {
      if (quiet) return;
      const auto e = r.values.find("elongation_m");
      std::fprintf(stderr, "[%d/%d] %-36s %-10s wall %7.2f s  elongation %s m\n", i + 1, n, r.name.c_str(),
                   r.status.c_str(), r.wall_s, e == r.values.end() ? "-" : std::to_string(e->second).c_str());
    };
    std::string scene_file_text;
    const std::vector<study::SensitivityRow> rows = study::run_sensitivity(scene, sets, only, scene_file_text, on);
    const fs::path dir(out);
    write_text_atomic((dir / "sensitivity.csv").string(), study::to_csv(rows));
    write_json_atomic((dir / "sensitivity.json").string(), {{"scene", scene},
                                                            {"overrides", sets},
                                                            {"scene_file_fnv1a", study::text_hash(scene_file_text)},
                                                            {"cases", study::to_json(rows)}});
    std::printf("%-36s %-10s %9s %9s %6s %9s %9s\n", "case", "status", "elong [m]", "h_R [m]", "held", "devices",
                "net kJ");
    for (const study::SensitivityRow& r : rows) {
      auto v = [&](const char* k, double scale) {
        const auto it = r.values.find(k);
        char b[32];
        if (it == r.values.end()) return std::string("-");
        std::snprintf(b, sizeof b, "%.3f", it->second * scale);
        return std::string(b);
      };
      const auto held = r.values.find("held");
      std::printf("%-36s %-10s %9s %9s %6s %9s %9s\n", r.name.c_str(), r.status.c_str(), v("elongation_m", 1).c_str(),
                  v("residual_height_m", 1).c_str(),
                  held == r.values.end() ? "-"
                  : held->second > 0     ? "yes"
                                         : "no",
                  v("devices_m", 1).c_str(), v("net_plastic_J", 1e-3).c_str());
    }
    std::printf("results in %s/ (sensitivity.csv, sensitivity.json)\n", out.c_str());
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "netfall study sensitivity: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "netfall study sensitivity: %s\n", e.what());
    return 4;
  }
  return 0;
}

}  // namespace nf::app
