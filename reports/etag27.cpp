#include "etag27.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "dossier_templates.h"

namespace nf::report {

std::string template_text(const std::string& name) {
  if (const char* dir = std::getenv("NETFALL_DOSSIER_TEMPLATES"); dir && *dir) {
    const std::filesystem::path p = std::filesystem::path(dir) / name;
    std::ifstream in(p, std::ios::binary);
    if (in) {
      std::ostringstream ss;
      ss << in.rdbuf();
      return ss.str();
    }
  }
  if (name == "dossier.html.mustache") return embedded::dossier_html;
  if (name == "dossier.css") return embedded::dossier_css;
  if (name == "etag27.json") return embedded::etag27_json;
  throw std::runtime_error("no dossier template named " + name);
}

Etag27 parse_etag27(const std::string& text, const std::string& origin) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw std::runtime_error(origin + ": not valid JSON (" + e.what() + ")");
  }
  auto need = [&](const nlohmann::json& o, const char* key) -> const nlohmann::json& {
    if (!o.is_object() || !o.contains(key)) throw std::runtime_error(origin + ": missing key '" + key + "'");
    return o.at(key);
  };
  auto number = [&](const nlohmann::json& o, const char* key) {
    const nlohmann::json& v = need(o, key);
    if (!v.is_number()) throw std::runtime_error(origin + ": '" + key + "' must be a number");
    return v.get<double>();
  };
  Etag27 e;
  e.basis = j.value("basis", "ETAG 027");
  e.table_source = j.value("table_source", "");
  for (const auto& c : need(j, "energy_classes")) {
    EnergyClass k;
    k.name = need(c, "class").get<std::string>();
    if (c.contains("sel_kJ") && c["sel_kJ"].is_number()) k.sel_kJ = c["sel_kJ"].get<double>();
    if (c.contains("mel_kJ") && c["mel_kJ"].is_number()) k.mel_kJ = c["mel_kJ"].get<double>();
    k.strictly_above = c.value("strictly_above", false);
    e.classes.push_back(k);
  }
  const auto& rh = need(j, "residual_height");
  e.cat_A_min = number(rh, "category_A_min_ratio");
  e.cat_C_max = number(rh, "category_C_max_ratio");
  e.sel1_min = number(j, "sel_launch1_min_residual_ratio");
  e.min_speed = number(j, "min_impact_speed_m_s");
  const auto& d = need(j, "block_density_kg_m3");
  if (!d.is_array() || d.size() != 2) throw std::runtime_error(origin + ": block_density_kg_m3 must be [min, max]");
  e.density_min = d[0].get<double>();
  e.density_max = d[1].get<double>();
  e.block_over_mesh = number(j, "block_min_size_over_mesh_opening");
  e.modules = static_cast<int>(number(j, "functional_modules"));
  e.impact_offset_max = number(need(j, "impact_point"), "max_offset_of_module_width");
  const auto& s = need(j, "simulation");
  e.balance_max_rel = number(s, "energy_balance_max_rel");
  e.stopped_speed = number(s, "stopped_speed_m_s");
  e.force_cfc = number(need(j, "force_channel"), "cfc");
  if (!(e.force_cfc > 0)) throw std::runtime_error(origin + ": force_channel.cfc must be a positive number [Hz]");
  return e;
}

const Etag27& etag27() {
  static const Etag27 e = parse_etag27(template_text("etag27.json"), "templates/dossier/etag27.json");
  return e;
}

std::string height_category(const Etag27& e, double ratio) {
  if (ratio >= e.cat_A_min) return "A";
  if (ratio > e.cat_C_max) return "B";
  return "C";
}

std::optional<EnergyClass> energy_class(const Etag27& e, double kJ, const std::string& level) {
  std::optional<EnergyClass> best;
  for (const EnergyClass& c : e.classes) {
    const std::optional<double>& b = level == "SEL" ? c.sel_kJ : c.mel_kJ;
    if (!b) continue;
    if (c.strictly_above ? kJ > *b : kJ >= *b) best = c;
  }
  return best;
}

std::string energy_class_text(const Etag27& e, double kJ, const std::string& level) {
  char buf[128];
  if (auto c = energy_class(e, kJ, level)) {
    const double b = *(level == "SEL" ? c->sel_kJ : c->mel_kJ);
    std::snprintf(buf, sizeof buf, "class %s (%s %s %.0f kJ)", c->name.c_str(), level.c_str(),
                  c->strictly_above ? ">" : "\u2265", b);
    return buf;
  }
  for (const EnergyClass& c : e.classes) {
    const std::optional<double>& b = level == "SEL" ? c.sel_kJ : c.mel_kJ;
    if (!b) continue;
    std::snprintf(buf, sizeof buf, "below class %s (%s < %.0f kJ)", c.name.c_str(), level.c_str(), *b);
    return buf;
  }
  return "no class table";
}

}  // namespace nf::report
