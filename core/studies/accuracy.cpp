#include "studies/accuracy.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "model/builder.h"
#include "procedures/runner.h"
#include "scene/reader.h"
#include "studies/scene_runs.h"
#include "studies/table_text.h"

namespace nf::study {

namespace {

std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

std::string dt_set(double dt) { return "solver.dt=" + num(dt); }

nlohmann::json num_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

// [m] The solver.perturbation the overrides set (the last one), 0 when none does.
double perturbation_of(const std::vector<std::string>& sets) {
  const std::string key = "solver.perturbation=";
  double p = 0;
  for (const std::string& s : sets)
    if (s.rfind(key, 0) == 0) p = std::stod(s.substr(key.size()));
  return p;
}

// The override that moves the free nodes for replicate rep (from 1) of a setting.
std::string replicate_set(const std::vector<std::string>& sets, int rep) {
  return "solver.perturbation=" + num(perturbation_of(sets) + rep * 1e-12);
}

}  // namespace

std::vector<Setting> default_settings(double dt, double dt_crit, bool has_sliding, bool has_plasticity) {
  std::vector<Setting> v;
  v.push_back({"dt", "dt/10 (reference)", {dt_set(dt / 10)}});
  v.push_back({"dt", "dt/4", {dt_set(dt / 4)}});
  v.push_back({"dt", "dt/2", {dt_set(dt / 2)}});
  v.push_back({"dt", "dt (scene)", {}});
  // Larger steps, up to 0.9 of the estimate (the estimate holds for the initial lengths;
  // sliding segments that shorten lower it during the run: the study shows what happens).
  const double top = 0.9 * dt_crit;
  for (double f : {2.0, 3.0})
    if (f * dt < 0.95 * top) v.push_back({"dt", num(f) + " dt", {dt_set(f * dt)}});
  if (top > 1.05 * dt) v.push_back({"dt", "0.9 dt_crit", {dt_set(top)}});
  for (double k : {1.5, 2.0}) {
    const double target = k * dt_crit;
    v.push_back(
        {"mass scaling", "ms " + num(k) + " dt_crit", {"solver.mass_scaling_dt=" + num(target), dt_set(0.9 * target)}});
  }
  if (has_sliding)
    for (double tol : {1e-6, 1e-3})
      v.push_back({"sliding solver", "tol " + num(tol), {"solver.sliding_tolerance=" + num(tol)}});
  if (has_plasticity) v.push_back({"ring law", "elastic rings", {"effects.plasticity=false"}});
  // The scene's step again, every free node moved by up to 1e-12 m: how far a change at
  // round-off carries, the floor under every other row's error.
  v.push_back({"round-off", "dt, nodes moved 1e-12 m", {"solver.perturbation=1e-12"}});
  return v;
}

std::map<std::string, double> results_of(const nlohmann::json& summary) {
  std::map<std::string, double> r;
  const auto& phases = summary.at("phases");
  double elong = kNaN, height = kNaN;
  const nlohmann::json* devices = nullptr;
  // From the first impact on: the initial equilibrium's transients (cables catching the
  // posts as the barrier settles) are no result of the test.
  bool launched = false;
  for (const auto& p : phases) {
    launched = launched || p.value("type", "") == "impact";
    if (!launched) continue;
    if (p.contains("max_deflection_m") && p["max_deflection_m"].is_number())
      elong = std::isfinite(elong) ? std::max(elong, p["max_deflection_m"].get<double>())
                                   : p["max_deflection_m"].get<double>();
    if (p.contains("residual_height_m") && p["residual_height_m"].is_number())
      height = p["residual_height_m"].get<double>();
    if (p.contains("sensors") && p["sensors"].is_object())
      for (auto it = p["sensors"].begin(); it != p["sensors"].end(); ++it)
        for (const char* key : {"max_tension_N", "max_filtered_N"})
          if (it.value().contains(key) && it.value()[key].is_number()) {
            // The filtered peak is the sensor's result (laboratories' CFC 60); the raw
            // peak of the 10 kHz samples is kept beside it.
            const double t = it.value()[key].get<double>();
            const std::string name = (std::string(key) == "max_filtered_N" ? "sensor:" : "sensor_raw:") + it.key();
            double& slot = r.try_emplace(name, t).first->second;
            slot = std::max(slot, t);
          }
    if (p.contains("devices") && p["devices"].is_object() && !p["devices"].empty()) devices = &p["devices"];
  }
  if (std::isfinite(elong)) r["elongation_m"] = elong;
  if (std::isfinite(height)) r["residual_height_m"] = height;
  if (devices)  // elongations are cumulative: the last phase's
    for (auto it = devices->begin(); it != devices->end(); ++it)
      if (it.value().is_number()) r["device:" + it.key()] = it.value().get<double>();
  return r;
}

std::vector<Outcome> run_accuracy(const std::string& scene, const std::vector<std::string>& base_sets,
                                  const std::vector<Setting>& settings, const OnOutcome& on_outcome, int replicates) {
  // The file is read once: every setting runs the same scene even if the file changes.
  const SceneDoc original = SceneDoc::load(scene);
  const std::string text = original.text(), file = original.file();
  std::vector<Outcome> rows;
  rows.reserve(settings.size());
  for (size_t i = 0; i < settings.size(); ++i) {
    Outcome o;
    o.setting = settings[i];
    o.reference = i == 0;
    std::vector<std::string> sets = base_sets;
    sets.insert(sets.end(), o.setting.sets.begin(), o.setting.sets.end());
    try {
      const Model m = model_with(text, file, sets);
      o.dt = m.dt;
      o.added_mass_rel = m.mass_scaling.added_rel;
      const RunResult r = run(m, RunOptions{});
      const nlohmann::json& j = r.summary;
      o.status = status_of(r);
      o.message = r.message;
      o.wall_s = j.value("wall_s", 0.0);
      o.time_factor = j.value("time_factor", 0.0);
      o.balance_error = j["energy"].value("balance_error_rel", kNaN);
      if (r.completed) o.values = results_of(j);
      for (int rep = 1; rep < replicates && r.completed; ++rep) {
        std::vector<std::string> rs = sets;
        rs.push_back(replicate_set(sets, rep));
        const RunResult rr = run(model_with(text, file, rs), RunOptions{});
        o.replicates.push_back(rr.completed ? results_of(rr.summary) : std::map<std::string, double>{});
      }
    } catch (const SceneError& e) {
      o.status = "refused";
      o.message = e.what();
    }
    if (o.reference && o.status != "completed")
      throw std::runtime_error("the reference setting (" + joined(o.setting.sets) +
                               ") did not complete: " + (o.message.empty() ? o.status : o.message));
    rows.push_back(std::move(o));
    if (on_outcome) on_outcome(rows.back(), static_cast<int>(i), static_cast<int>(settings.size()));
  }
  compare(rows);
  return rows;
}

void compare(std::vector<Outcome>& rows) {
  if (rows.empty()) return;
  const Outcome& ref = rows.front();
  double sensor_scale = 0, raw_scale = 0, device_scale = 0;
  for (const auto& [k, v] : ref.values) {
    if (k.rfind("sensor:", 0) == 0) sensor_scale = std::max(sensor_scale, std::abs(v));
    if (k.rfind("sensor_raw:", 0) == 0) raw_scale = std::max(raw_scale, std::abs(v));
    if (k.rfind("device:", 0) == 0) device_scale = std::max(device_scale, std::abs(v));
  }
  // The errors of one run's results against the reference's.
  struct Errors {
    double elongation = kNaN, height = kNaN, sensors = kNaN, sensors_raw = kNaN, devices = kNaN, max = kNaN;
  };
  auto errors_of = [&](const std::map<std::string, double>& values) {
    Errors x;
    auto rel = [&](const char* key) {
      const auto a = ref.values.find(key);
      const auto b = values.find(key);
      if (a == ref.values.end() || b == values.end() || a->second == 0) return kNaN;
      return std::abs(b->second - a->second) / std::abs(a->second);
    };
    x.elongation = rel("elongation_m");
    x.height = rel("residual_height_m");
    // Each sensor (device) against its own reference value, among those that carry at
    // least a tenth of the largest reference value (the rest is noise on a small load).
    auto worst = [&](const char* prefix, double scale) {
      if (!(scale > 0)) return kNaN;
      double w = 0;
      for (const auto& [k, v] : ref.values) {
        if (k.rfind(prefix, 0) != 0 || std::abs(v) < 0.1 * scale) continue;
        const auto b = values.find(k);
        if (b == values.end()) return kNaN;
        w = std::max(w, std::abs(b->second - v) / std::abs(v));
      }
      return w;
    };
    x.sensors = worst("sensor:", sensor_scale);
    x.sensors_raw = worst("sensor_raw:", raw_scale);  // beside, not in max
    // Devices that barely move (< 1 mm at most) carry no signal worth a ratio.
    x.devices = worst("device:", device_scale > 1e-3 ? device_scale : 0.0);
    for (double e : {x.elongation, x.height, x.sensors, x.devices})
      if (std::isfinite(e)) x.max = std::isfinite(x.max) ? std::max(x.max, e) : e;
    return x;
  };
  for (Outcome& o : rows) {
    o.err_elongation = o.err_height = o.err_sensors = o.err_sensors_raw = o.err_devices = o.err_max = kNaN;
    o.err_max_lo = o.err_max_hi = kNaN;
    if (o.status != "completed") continue;
    const Errors x = errors_of(o.values);
    o.err_elongation = x.elongation, o.err_height = x.height, o.err_sensors = x.sensors;
    o.err_sensors_raw = x.sensors_raw, o.err_devices = x.devices, o.err_max = x.max;
    if (o.replicates.empty()) continue;
    o.err_max_lo = o.err_max_hi = o.err_max;
    for (const auto& v : o.replicates) {
      const double e = errors_of(v).max;  // a replicate that did not complete: NaN, no band
      o.err_max_lo = std::min(o.err_max_lo, e), o.err_max_hi = std::max(o.err_max_hi, e);
      if (!std::isfinite(e)) o.err_max_lo = o.err_max_hi = kNaN;
    }
  }
  for (Outcome& o : rows) {
    o.pareto = false;
    if (o.status != "completed" || !std::isfinite(o.err_max)) continue;
    bool dominated = false;
    for (const Outcome& p : rows) {
      if (&p == &o || p.status != "completed" || !std::isfinite(p.err_max)) continue;
      if (p.wall_s <= o.wall_s && p.err_max <= o.err_max && (p.wall_s < o.wall_s || p.err_max < o.err_max))
        dominated = true;
    }
    o.pareto = !dominated;
  }
}

std::string to_csv(const std::vector<Outcome>& rows) {
  std::set<std::string> keys;
  for (const Outcome& o : rows)
    for (const auto& kv : o.values) keys.insert(kv.first);
  std::string s =
      "group,label,overrides,status,dt_s,wall_s,time_factor,balance_error_rel,added_mass_rel,"
      "err_elongation,err_residual_height,err_sensors,err_sensors_raw,err_devices,err_max,reference,pareto,"
      "err_max_lo,err_max_hi";
  for (const std::string& k : keys) s += "," + k;
  s += "\n";
  for (const Outcome& o : rows) {
    s += csv_quote(o.setting.group) + "," + csv_quote(o.setting.label) + "," + csv_quote(joined(o.setting.sets)) + "," +
         o.status + "," + csv_cell(o.dt) + "," + csv_cell(o.wall_s) + "," + csv_cell(o.time_factor) + "," +
         csv_cell(o.balance_error) + "," + csv_cell(o.added_mass_rel) + "," + csv_cell(o.err_elongation) + "," +
         csv_cell(o.err_height) + "," + csv_cell(o.err_sensors) + "," + csv_cell(o.err_sensors_raw) + "," +
         csv_cell(o.err_devices) + "," + csv_cell(o.err_max) + "," + (o.reference ? "1" : "0") + "," +
         (o.pareto ? "1" : "0") + "," + csv_cell(o.err_max_lo) + "," + csv_cell(o.err_max_hi);
    for (const std::string& k : keys) {
      const auto it = o.values.find(k);
      s += "," + (it == o.values.end() ? std::string() : csv_cell(it->second));
    }
    s += "\n";
  }
  return s;
}

nlohmann::json to_json(const std::vector<Outcome>& rows) {
  nlohmann::json a = nlohmann::json::array();
  for (const Outcome& o : rows) {
    nlohmann::json r;
    r["group"] = o.setting.group;
    r["label"] = o.setting.label;
    r["overrides"] = o.setting.sets;
    r["status"] = o.status;
    if (!o.message.empty()) r["message"] = o.message;
    r["dt_s"] = o.dt;
    r["wall_s"] = o.wall_s;
    r["time_factor"] = o.time_factor;
    r["balance_error_rel"] = num_or_null(o.balance_error);
    r["added_mass_rel"] = o.added_mass_rel;
    r["errors"] = {{"elongation", num_or_null(o.err_elongation)}, {"residual_height", num_or_null(o.err_height)},
                   {"sensors", num_or_null(o.err_sensors)},       {"sensors_raw", num_or_null(o.err_sensors_raw)},
                   {"devices", num_or_null(o.err_devices)},       {"max", num_or_null(o.err_max)}};
    r["reference"] = o.reference;
    r["pareto"] = o.pareto;
    r["values"] = o.values;
    if (!o.replicates.empty()) {
      r["replicates"] = o.replicates;
      r["errors"]["max_band"] = {num_or_null(o.err_max_lo), num_or_null(o.err_max_hi)};
    }
    a.push_back(std::move(r));
  }
  return a;
}

std::vector<Outcome> from_json(const nlohmann::json& settings) {
  std::vector<Outcome> rows;
  for (const auto& r : settings) {
    Outcome o;
    o.setting.group = r.at("group").get<std::string>();
    o.setting.label = r.at("label").get<std::string>();
    o.setting.sets = r.at("overrides").get<std::vector<std::string>>();
    o.status = r.at("status").get<std::string>();
    o.message = r.value("message", "");
    o.dt = r.value("dt_s", 0.0);
    o.wall_s = r.value("wall_s", 0.0);
    o.time_factor = r.value("time_factor", 0.0);
    o.balance_error = r["balance_error_rel"].is_number() ? r["balance_error_rel"].get<double>() : kNaN;
    o.added_mass_rel = r.value("added_mass_rel", 0.0);
    o.values = r.at("values").get<std::map<std::string, double>>();
    if (r.contains("replicates")) o.replicates = r["replicates"].get<std::vector<std::map<std::string, double>>>();
    o.reference = r.value("reference", false);
    rows.push_back(std::move(o));
  }
  if (rows.empty() || !rows.front().reference)
    throw std::runtime_error("the study's first setting is not its reference");
  compare(rows);
  return rows;
}

}  // namespace nf::study
