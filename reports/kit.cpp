// The test set-up and the launches, from the scene text stored in run.h5 (the components
// describe themselves in summary.json, ComponentKind::describe).
// The scene was validated by the run; this reads it tolerantly (a key it does not know is
// listed, never an error), so an older or newer scene still gives a dossier.
#include <cmath>
#include <set>
#include <toml++/toml.h>

#include "dossier.h"
#include "base/format.h"
#include "components/registry.h"
#include "scene/reader.h"

namespace nf::report {

namespace {

Opt num(const toml::node_view<const toml::node>& v) {
  if (auto d = v.value<double>()) return *d;
  if (auto i = v.value<int64_t>()) return static_cast<double>(*i);
  return std::nullopt;
}

std::optional<V3> vec3(const toml::node_view<const toml::node>& v) {
  const toml::array* a = v.as_array();
  if (!a || a->size() != 3) return std::nullopt;
  V3 out{};
  for (size_t i = 0; i < 3; ++i) {
    auto x = num(toml::node_view<const toml::node>(a->get(i)));
    if (!x) return std::nullopt;
    out[i] = *x;
  }
  return out;
}

std::string str(const toml::node_view<const toml::node>& v, const std::string& def = "") {
  return v.value<std::string>().value_or(def);
}

std::vector<std::string> strings(const toml::node_view<const toml::node>& v) {
  std::vector<std::string> out;
  if (const toml::array* a = v.as_array())
    for (const toml::node& n : *a)
      if (auto s = n.value<std::string>()) out.push_back(*s);
  return out;
}

// The elements of [[key]] that are in the scene (a `when` the [variants] table does not
// select leaves its element out, as the solver does).
std::vector<const toml::table*> tables(const toml::table& root, const char* key) {
  std::vector<const toml::table*> out;
  if (const toml::array* a = root[key].as_array())
    for (const toml::node& n : *a)
      if (const toml::table* t = n.as_table(); t && variant_selected(root, *t)) out.push_back(t);
  return out;
}

}  // namespace

void read_scene(const std::string& text, Dossier& d, std::vector<LaunchSpec>& launches) {
  Kit& kit = d.kit;
  toml::table parsed;
  try {
    parsed = toml::parse(std::string_view(text), std::string_view("scene_text"));
  } catch (const toml::parse_error& e) {
    kit.parse_error = std::string(e.description());
    return;
  } catch (const std::exception& e) {
    kit.parse_error = e.what();
    return;
  }
  kit.parsed = true;
  const toml::table& root = parsed;
  d.scene_name = str(root["meta"]["name"]);
  d.scene_description = str(root["meta"]["description"]);
  d.sensitivity_entries = static_cast<int>(tables(root, "sensitivity").size());
  if (auto g = vec3(root["solver"]["gravity"])) d.gravity = *g;

  if (const toml::table* g = root["ground"].as_table()) {
    std::string spec = "plane";
    if (auto p = vec3((*g)["point"])) spec += " through " + fmt::vec((*p)[0], (*p)[1], (*p)[2]) + " m";
    if (auto n = vec3((*g)["normal"])) spec += ", normal " + fmt::vec((*n)[0], (*n)[1], (*n)[2]);
    spec += ", friction \u03bc = " + fmt::fixed(num((*g)["friction"]).value_or(0.5), 2);
    kit.components.push_back({"Ground", "\u2014", "1", spec});
  }
  {
    const toml::node_view<const toml::node> c = root["contact"];
    kit.contact = "penalty contact between blocks and every segment: stiffness " +
                  fmt::stiffness(num(c["stiffness"]).value_or(1e7)) + " per contact, damping ratio " +
                  fmt::fixed(num(c["damping_ratio"]).value_or(0), 2) +
                  ", friction \u03bc = " + fmt::fixed(num(c["friction"]).value_or(0.5), 2) +
                  " (tangential stiffness ratio " + fmt::fixed(num(c["tangential_ratio"]).value_or(0.5), 2) + ")";
  }
  // Measures and direction.
  std::optional<V3> dir_measures;
  if (const toml::table* m = root["measures"].as_table()) {
    const auto up = strings((*m)["upper"]), lo = strings((*m)["lower"]), span = strings((*m)["span"]);
    if (!up.empty() && !lo.empty()) {
      kit.measures =
          "h is the smallest distance, normal to the impact direction, from the nodes of the upper cable(s) " +
          fmt::names(up) + (span.size() == 2 ? " between " + span[0] + " and " + span[1] : std::string()) +
          " to the lower cable(s) " + fmt::names(lo) +
          "; h_N before the first launch, h_R at the end of a launch's hold (block in the net) and after its removal.";
    } else {
      kit.measures = "[measures] names no upper and lower cables: the nominal and residual heights are not defined.";
    }
    if (auto v = vec3((*m)["direction"]); v && std::hypot((*v)[0], (*v)[1], (*v)[2]) > 0) dir_measures = v;
  } else {
    kit.measures =
        "The scene has no [measures] table: the nominal and residual heights (h_N, h_R) are not defined, "
        "and the checks that need them are N.A.";
  }
  // Launches: the [test] preset's, repeated, or the impact phases in order.
  auto read_launch = [&](const toml::table& t) {
    LaunchSpec l;
    l.boulder = str(t["boulder"]);
    l.speed = num(t["speed"]);
    l.energy_J = num(t["energy"]);
    l.gap = num(t["gap"]);
    if (auto tg = vec3(t["target"])) {
      l.has_target = true;
      l.target = *tg;
      const V3 g = d.gravity;
      const double gn = std::hypot(g[0], g[1], g[2]);
      V3 dir = gn > 0 ? V3{g[0] / gn, g[1] / gn, g[2] / gn} : V3{0, 0, -1};
      if (auto dv = vec3(t["direction"])) {
        const double n = std::hypot((*dv)[0], (*dv)[1], (*dv)[2]);
        if (n > 0) dir = {(*dv)[0] / n, (*dv)[1] / n, (*dv)[2] / n};
      }
      l.direction = dir;
    } else {
      if (auto p = vec3(t["position"])) l.position = *p;
      if (auto v = vec3(t["velocity"])) {
        l.velocity = *v;
        const double n = std::hypot((*v)[0], (*v)[1], (*v)[2]);
        l.speed = n;
        if (n > 0) l.direction = {(*v)[0] / n, (*v)[1] / n, (*v)[2] / n};
      }
    }
    return l;
  };
  if (const toml::table* t = root["test"].as_table()) {
    const std::string proto = str((*t)["protocol"], "MEL");
    const int n = proto == "MEL"   ? 1
                  : proto == "SEL" ? 2
                                   : static_cast<int>((*t)["launches"].value<int64_t>().value_or(15));
    const LaunchSpec l = read_launch(*t);
    for (int k = 0; k < n; ++k) launches.push_back(l);
    kit.protocol = "[test] preset, protocol " + proto + " (" + std::to_string(n) + (n == 1 ? " launch" : " launches") +
                   "): equilibrium " + fmt::s(num((*t)["equilibrium_time"]).value_or(2.0), 2) +
                   ", then per launch impact " + fmt::s(num((*t)["impact_time"]).value_or(0.4), 2) + " and hold " +
                   fmt::s(num((*t)["hold_time"]).value_or(3.0), 2) +
                   (proto == "SEL" || (proto == "repeat" && (*t)["removal"].value<bool>().value_or(true))
                        ? ", block removal " + fmt::s(num((*t)["removal_time"]).value_or(3.0), 2)
                        : std::string());
  } else {
    std::string seq;
    for (const toml::table* t : tables(root, "phase")) {
      const std::string type = str((*t)["type"], "dynamic");
      if (type == "impact") launches.push_back(read_launch(*t));
      seq += (seq.empty() ? "" : " \u2192 ") + str((*t)["name"]) + " (" + type + ", " +
             fmt::s(num((*t)["duration"]).value_or(0), 2) + ")";
    }
    kit.protocol = "[[phase]] tables: " + seq;
  }
  // The impact direction of the measures: [measures] direction, else the first launch's,
  // else gravity (as the solver's measures).
  if (dir_measures) {
    const V3 v = *dir_measures;
    const double n = std::hypot(v[0], v[1], v[2]);
    d.direction = {v[0] / n, v[1] / n, v[2] / n};
    d.direction_source = "[measures] direction";
  } else if (!launches.empty() &&
             std::hypot(launches[0].direction[0], launches[0].direction[1], launches[0].direction[2]) > 0) {
    d.direction = launches[0].direction;
    d.direction_source = "first launch";
  } else {
    const V3 g = d.gravity;
    const double n = std::hypot(g[0], g[1], g[2]);
    d.direction = n > 0 ? V3{g[0] / n, g[1] / n, g[2] / n} : V3{0, 0, -1};
    d.direction_source = "gravity";
  }
  // Tables the dossier describes: the scene-level ones here, the component kinds' (and the
  // tables their build reads) from their kit rows.
  std::set<std::string> known = {"meta", "solver",   "output",  "contact", "ground",   "sensor",    "phase",
                                 "test", "measures", "effects", "curtain", "variants", "ring_type", "sensitivity"};
  for (const ComponentKind& k : component_kinds()) known.insert(k.name);
  for (const VariantChoice& c : variant_choices(root)) kit.variants.push_back({c.name, c.value, c.values});
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (known.count(key)) continue;
    const toml::array* a = v.as_array();
    kit.other.push_back(key + (a ? " (" + std::to_string(a->size()) + " tables)" : std::string()));
  }
}

}  // namespace nf::report
