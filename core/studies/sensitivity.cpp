#include "studies/sensitivity.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "base/hash.h"
#include "model/builder.h"
#include "procedures/runner.h"
#include "scene/reader.h"
#include "studies/scene_runs.h"
#include "studies/table_text.h"

namespace nf::study {

namespace {

double number_or(const nlohmann::json& j, const char* key, double def) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : def;
}

}  // namespace

std::string text_hash(const std::string& text) { return fnv1a_hex(text); }

std::map<std::string, double> sensitivity_values(const nlohmann::json& summary) {
  std::map<std::string, double> v;
  const nlohmann::json& phases = summary.at("phases");
  const nlohmann::json* first = nullptr;  // the first launch's impact phase
  const nlohmann::json* devices = nullptr;
  bool held = true;
  double torn = 0, post = 0, height = NAN;
  for (const auto& p : phases) {
    if (p.value("type", "") == "impact") {
      if (!first) first = &p;
      held = held && p.value("boulder_stopped", false);
    }
    if (!first) continue;
    torn += number_or(p, "rings_broken_phase", 0.0);
    if (p.contains("posts") && p["posts"].is_object())
      for (const auto& [name, q] : p["posts"].items()) post = std::max(post, number_or(q, "max_compression_N", 0.0));
    if (p.contains("devices") && p["devices"].is_object() && !p["devices"].empty()) devices = &p["devices"];
    height = number_or(p, "residual_height_m", height);
  }
  if (!first) return v;
  v["elongation_m"] = number_or(*first, "max_deflection_m", NAN);
  if (std::isfinite(height)) v["residual_height_m"] = height;
  v["held"] = held && torn == 0 ? 1.0 : 0.0;
  v["rings_torn"] = torn;
  v["post_compression_N"] = post;
  if (first->contains("energy")) {
    const nlohmann::json& e = (*first)["energy"];
    v["energy_in_J"] = number_or(e, "external_J", NAN);
    v["net_plastic_J"] = number_or(e, "net_plastic_J", 0.0);
    v["brakes_J"] = number_or(e, "brakes_J", 0.0);
    v["friction_J"] = number_or(e, "sliding_friction_J", 0.0) + number_or(e, "friction_J", 0.0);
  }
  if (devices) {
    double sum = 0;
    for (const auto& [name, x] : devices->items())
      if (x.is_number()) sum += x.get<double>();
    v["devices_m"] = sum;
  }
  return v;
}

std::vector<SensitivityRow> run_sensitivity(const std::string& scene, const std::vector<std::string>& base_sets,
                                            const std::vector<std::string>& only, std::string& scene_file_text,
                                            const OnRow& on_row) {
  // The file is read once: every case runs the same scene even if the file changes.
  const SceneDoc original = SceneDoc::load(scene);
  const std::string text = original.text(), file = original.file();
  const Model base = model_with(text, file, base_sets);
  scene_file_text = base.scene_file_text;
  std::vector<SensitivityRow> rows(1);
  rows[0].name = "scene as it stands";
  for (const std::string& n : only)
    if (std::none_of(base.sensitivity.begin(), base.sensitivity.end(),
                     [&](const SensitivityCase& c) { return c.name == n; }))
      throw std::invalid_argument("the scene has no [[sensitivity]] entry named \"" + n + "\"");
  for (const SensitivityCase& c : base.sensitivity)
    if (only.empty() || std::find(only.begin(), only.end(), c.name) != only.end())
      rows.push_back({c.name, c.basis, c.sets, "", "", 0, {}});
  for (size_t i = 0; i < rows.size(); ++i) {
    SensitivityRow& r = rows[i];
    std::vector<std::string> sets = base_sets;
    sets.insert(sets.end(), r.sets.begin(), r.sets.end());
    try {
      Model alternative;
      if (i > 0) alternative = model_with(text, file, sets);
      const RunResult res = run(i == 0 ? base : alternative, RunOptions{});
      r.status = status_of(res);
      r.message = res.message;
      r.wall_s = res.summary.value("wall_s", 0.0);
      if (res.completed) r.values = sensitivity_values(res.summary);
    } catch (const SceneError& e) {
      r.status = "refused";
      r.message = e.what();
    }
    if (i == 0 && r.status != "completed")
      throw std::runtime_error("the scene as it stands did not complete: " +
                               (r.message.empty() ? r.status : r.message));
    if (on_row) on_row(r, static_cast<int>(i), static_cast<int>(rows.size()));
  }
  return rows;
}

nlohmann::json to_json(const std::vector<SensitivityRow>& rows) {
  nlohmann::json a = nlohmann::json::array();
  for (const SensitivityRow& r : rows) {
    nlohmann::json j{{"name", r.name},     {"basis", r.basis},   {"overrides", r.sets},
                     {"status", r.status}, {"wall_s", r.wall_s}, {"values", r.values}};
    if (!r.message.empty()) j["message"] = r.message;
    a.push_back(std::move(j));
  }
  return a;
}

std::vector<SensitivityRow> sensitivity_from_json(const nlohmann::json& rows) {
  std::vector<SensitivityRow> v;
  for (const auto& j : rows) {
    SensitivityRow r;
    r.name = j.at("name").get<std::string>();
    r.basis = j.value("basis", "");
    r.sets = j.at("overrides").get<std::vector<std::string>>();
    r.status = j.at("status").get<std::string>();
    r.message = j.value("message", "");
    r.wall_s = j.value("wall_s", 0.0);
    r.values = j.at("values").get<std::map<std::string, double>>();
    v.push_back(std::move(r));
  }
  if (v.empty()) throw std::runtime_error("the study holds no rows");
  return v;
}

std::string to_csv(const std::vector<SensitivityRow>& rows) {
  std::set<std::string> keys;
  for (const SensitivityRow& r : rows)
    for (const auto& kv : r.values) keys.insert(kv.first);
  std::string s = "name,basis,overrides,status,wall_s";
  for (const std::string& k : keys) s += "," + k;
  s += "\n";
  for (const SensitivityRow& r : rows) {
    s += csv_quote(r.name) + "," + csv_quote(r.basis) + "," + csv_quote(joined(r.sets)) + "," + r.status + "," +
         csv_cell(r.wall_s);
    for (const std::string& k : keys) {
      const auto it = r.values.find(k);
      s += "," + (it == r.values.end() ? std::string() : csv_cell(it->second));
    }
    s += "\n";
  }
  return s;
}

}  // namespace nf::study
