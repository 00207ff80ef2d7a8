// The dossier model from the run folder: summary.json, run.h5 (scene text, frames, sensor
// series, phase table) and rendered frames. Every number of the dossier comes from here.
#include "dossier.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <regex>
#include <stdexcept>

#include "base/format.h"
#include "histories.h"
#include "io/json_file.h"
#include "io/run_file.h"
#include "measures/channel_filter.h"

namespace nf::report {

namespace fs = std::filesystem;

namespace {

Opt jnum(const nlohmann::json& j, const char* key) {
  if (!j.is_object()) return std::nullopt;
  auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return std::nullopt;
  const double v = it->get<double>();
  return std::isfinite(v) ? Opt(v) : std::nullopt;
}
std::optional<bool> jbool(const nlohmann::json& j, const char* key) {
  if (!j.is_object()) return std::nullopt;
  auto it = j.find(key);
  if (it == j.end() || !it->is_boolean()) return std::nullopt;
  return it->get<bool>();
}
std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> out;
  size_t at = 0;
  while (at < text.size()) {
    const size_t nl = text.find('\n', at);
    out.push_back(text.substr(at, nl == std::string::npos ? std::string::npos : nl - at));
    if (nl == std::string::npos) break;
    at = nl + 1;
  }
  return out;
}
std::string jstr(const nlohmann::json& j, const char* key, const std::string& def = "") {
  if (!j.is_object()) return def;
  auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : def;
}
std::map<std::string, double> ledger(const nlohmann::json& e) {
  std::map<std::string, double> out;
  if (e.is_object())
    for (auto it = e.begin(); it != e.end(); ++it)
      if (it->is_number()) out[it.key()] = it->get<double>();
  return out;
}

std::string file_time(const fs::path& p) {
  std::error_code ec;
  const auto ft = fs::last_write_time(p, ec);
  if (ec) return "";
  const auto sys = std::chrono::time_point_cast<std::chrono::system_clock::duration>(
      ft - fs::file_time_type::clock::now() + std::chrono::system_clock::now());
  const std::time_t tt = std::chrono::system_clock::to_time_t(sys);
  char buf[64];
  std::tm tm{};
  gmtime_r(&tt, &tm);
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

double polyhedron_volume(const BodyShapeRecord& b) {
  if (b.kind == "sphere") return 4.0 / 3.0 * M_PI * b.radius * b.radius * b.radius;
  double v = 0;
  for (const auto& f : b.faces) {
    if (f.size() < 3) continue;
    const Vec3& a = b.vertices[f[0]];
    for (size_t i = 1; i + 1 < f.size(); ++i) v += a.dot(b.vertices[f[i]].cross(b.vertices[f[i + 1]])) / 6.0;
  }
  return std::fabs(v);
}

FrameShape shape_at(const RunReader& r, int k) {
  FrameShape f;
  f.frame = k;
  f.t = r.frame_time(k);
  std::vector<Vec3> x;
  r.positions(k, x);
  f.x.reserve(x.size());
  for (const Vec3& p : x) f.x.push_back({p.x(), p.y(), p.z()});
  for (const Vec3& p : r.body_position(k)) f.body_x.push_back({p.x(), p.y(), p.z()});
  for (const Quat& q : r.body_orientation(k)) f.body_q.push_back({q.w(), q.x(), q.y(), q.z()});
  return f;
}

// Trailing digits of a file stem: frame_00123.png -> 123.
int frame_number(const std::string& path) {
  const std::string stem = fs::path(path).stem().string();
  size_t e = stem.size(), b = e;
  while (b > 0 && std::isdigit(static_cast<unsigned char>(stem[b - 1]))) --b;
  if (b == e) return -1;
  try {
    return std::stoi(stem.substr(b, e - b));
  } catch (...) {
    return -1;
  }
}

// Where a launch's energy went: ledger differences from the phase before its impact to
// the end of its hold (the impact's end without one); the devices in L.devices' order.
std::vector<EnergyShare> energy_split(const nlohmann::json& sp, const Launch& L, double* energy_in) {
  const int last = L.hold >= 0 ? L.hold : L.impact;
  const nlohmann::json none = nlohmann::json::object();
  const nlohmann::json& before = L.impact > 0 ? sp[L.impact - 1] : none;
  const auto term = [&](const nlohmann::json& p, const char* key) {
    return p.contains("energy") ? jnum(p["energy"], key).value_or(0) : 0.0;
  };
  const auto diff = [&](const nlohmann::json& a, const nlohmann::json& b, std::initializer_list<const char*> keys) {
    double v = 0;
    for (const char* k : keys) v += term(b, k) - term(a, k);
    return v;
  };
  const nlohmann::json& end = sp[last];
  std::vector<EnergyShare> out;
  out.push_back({"net plasticity (rings, clips)", "net", diff(before, end, {"net_plastic_J"})});
  for (const DeviceResult& dv : L.devices) {
    double was = 0;
    if (before.contains("device_details") && before["device_details"].contains(dv.name))
      was = jnum(before["device_details"][dv.name], "dissipated_J").value_or(0);
    out.push_back({"dissipator " + dv.name, "dissipators", dv.dissipated_J - was});
  }
  out.push_back({"cable sliding friction", "friction", diff(before, end, {"sliding_friction_J"})});
  out.push_back({"contact friction and damping", "friction", diff(before, end, {"friction_J", "contact_damping_J"})});
  out.push_back({"damping during the impact", "damping", diff(before, sp[L.impact], {"damping_J"})});
  if (L.hold >= 0)
    out.push_back(
        {"rebound and vibration removed by the hold's relaxation", "rebound", diff(sp[L.impact], end, {"damping_J"})});
  // The rest: what the launch brought in (external work, and the fall of the barrier and
  // block under gravity) and is still stored (elastic, kinetic) or is the balance error.
  *energy_in = diff(before, end, {"external_J"}) - diff(before, end, {"gravitational_J"});
  double shown = 0;
  for (const EnergyShare& e : out) shown += e.J;
  out.push_back({"stored at the end (elastic, kinetic) and balance error", "rest", *energy_in - shown});
  return out;
}

// The components' kit rows (summary.json "kit", ComponentKind::describe), with the facts
// the checks compute with: the blocks, the net's ring opening, the devices' order.
void read_kit_rows(const nlohmann::json& s, Dossier& d) {
  if (!s.contains("kit") || !s["kit"].is_array()) return;
  for (const auto& row : s["kit"]) {
    if (!row.is_object()) continue;
    d.kit.components.push_back({jstr(row, "kind"), jstr(row, "name"), jstr(row, "count"), jstr(row, "spec")});
    const std::string table = jstr(row, "table");
    const nlohmann::json& v = row.contains("values") ? row["values"] : nlohmann::json::object();
    if (table == "ring_net") {
      if (const Opt D = jnum(v, "opening_m"); D && (!d.kit.ring_opening_m || *D < *d.kit.ring_opening_m))
        d.kit.ring_opening_m = D;
    } else if (table == "dissipator") {
      d.kit.devices.push_back(jstr(row, "name"));
    } else if (table == "boulder") {
      BlockInfo b;
      b.name = jstr(row, "name");
      b.edge = jnum(v, "edge_m");
      b.shape = b.edge ? "etag" : "sphere";
      b.radius = jnum(v, "radius_m");
      b.bevel = jnum(v, "bevel");
      b.min_size_m = jnum(v, "min_size_m");
      b.mass = jnum(v, "mass_kg").value_or(0);
      d.blocks.push_back(b);
    }
  }
}

}  // namespace

// The study of --sensitivity, refused when it was made on another scene file than the run's.
void read_sensitivity(const std::string& file, const std::string& scene_file_text, Dossier& d) {
  const nlohmann::json j = read_json(file);
  if (!j.is_object() || !j.contains("cases") || !j.contains("scene_file_fnv1a"))
    throw std::runtime_error(file + ": not a netfall sensitivity study (no 'cases' or 'scene_file_fnv1a')");
  const std::string hash = study::text_hash(scene_file_text);
  if (j["scene_file_fnv1a"] != hash)
    throw std::runtime_error(file + ": the study was made on another scene file (FNV-1a " +
                             j["scene_file_fnv1a"].get<std::string>() + ", the run's " + hash + ")");
  d.sensitivity.file = file;
  d.sensitivity.overrides = j.value("overrides", std::vector<std::string>{});
  d.sensitivity.rows = study::sensitivity_from_json(j["cases"]);
  std::error_code ec;
  d.inputs.push_back({fs::path(file).filename().string(), std::to_string(fs::file_size(file, ec)), file_time(file)});
}

Dossier build_dossier(const std::string& run_dir, const ReportOptions& o) {
  Dossier d;
  d.etag = etag27();
  d.run_dir = run_dir;
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec)) throw std::runtime_error(run_dir + ": run folder not found");
  const fs::path h5 = fs::path(run_dir) / "run.h5", sj = fs::path(run_dir) / "summary.json";
  if (!fs::exists(h5, ec))
    throw std::runtime_error(h5.string() + ": run file not found (a dossier needs the run's run.h5 and summary.json)");
  if (!fs::exists(sj, ec))
    throw std::runtime_error(sj.string() + ": summary not found (a dossier needs the run's run.h5 and summary.json)");
  if (o.test != "" && o.test != "MEL" && o.test != "SEL")
    throw std::runtime_error("unknown test '" + o.test + "' (expected MEL, SEL or empty)");

  // summary.json
  const nlohmann::json s = read_json(sj.string());
  if (!s.is_object() || !s.contains("phases") || !s["phases"].is_array())
    throw std::runtime_error(sj.string() + ": not a netfall run summary (no 'phases' list)");
  for (const auto& p : s["phases"])
    if (!p.is_object() || !p.contains("name") || !p.contains("type"))
      throw std::runtime_error(sj.string() + ": not a netfall run summary (a phase without name or type)");

  // run.h5: the reader names the file and what is wrong.
  RunReader r(h5.string());
  if (r.n_frames() == 0) throw std::runtime_error(h5.string() + ": the run file holds no frame");
  for (const fs::path& p : {h5, sj}) {
    const auto size = fs::file_size(p, ec);
    d.inputs.push_back({p.filename().string(), ec ? "?" : std::to_string(size), file_time(p)});
  }

  {
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&now, &tm);
    char buf[64];
    std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
    d.generated_at = buf;
  }
  // One run's pair: run.h5 and summary.json carry the same run id and scene hash (files
  // written before they did carry none and are taken as they are).
  for (const char* key : {"run_id", "scene_hash"})
    if (r.has_attr(key) && s.contains(key) && !r.attr(key).empty() && r.attr(key) != jstr(s, key))
      throw std::runtime_error(run_dir + ": summary.json and run.h5 come from different runs (" + key + " " +
                               jstr(s, key) + " against " + r.attr(key) + "); run the scene again into this folder");
  d.scene_path = r.has_attr("scene_path") ? r.attr("scene_path") : jstr(s, "scene");
  d.program_version = r.has_attr("program_version") ? r.attr("program_version") : jstr(s, "program_version");
  d.source_revision = r.has_attr("source_revision") ? r.attr("source_revision") : jstr(s, "source_revision");
  d.scene_text = r.has_attr("scene_text") ? r.attr("scene_text") : "";
  d.scene_file_text = r.has_attr("scene_file_text") ? r.attr("scene_file_text") : "";
  d.scene_overrides_known = r.has_attr("scene_overrides");
  if (d.scene_overrides_known)
    for (const std::string& line : split_lines(r.attr("scene_overrides")))
      if (!line.empty()) d.scene_overrides.push_back(line);
  if (!o.sensitivity.empty())
    read_sensitivity(o.sensitivity, r.has_attr("scene_file_text") ? r.attr("scene_file_text") : "", d);
  d.frame_rate = r.has_attr("frame_rate") ? r.attr_double("frame_rate") : 0;
  d.force_rate = r.has_attr("force_rate") ? r.attr_double("force_rate") : 0;
  d.status = jstr(s, "status", "unknown");
  d.message = jstr(s, "message");
  d.wall_s = jnum(s, "wall_s").value_or(0);
  d.simulated_s = jnum(s, "simulated_s").value_or(0);
  d.time_factor = jnum(s, "time_factor").value_or(0);
  d.dt = jnum(s, "dt").value_or(r.has_attr("dt") ? r.attr_double("dt") : 0);
  d.dt_critical = jnum(s, "dt_critical");
  d.steps = s.value("steps", int64_t{0});
  if (s.contains("effects") && s["effects"].is_array())
    for (const auto& e : s["effects"])
      if (e.is_string()) d.effects.push_back(e.get<std::string>());
  if (s.contains("warnings") && s["warnings"].is_array())
    for (const auto& e : s["warnings"])
      if (e.is_string()) d.warnings.push_back(e.get<std::string>());
  d.energy = ledger(s.value("energy", nlohmann::json::object()));
  d.balance_error_rel = jnum(s.value("energy", nlohmann::json::object()), "balance_error_rel");
  d.model_counts = s.value("model", nlohmann::json::object());

  std::vector<LaunchSpec> specs;
  if (d.scene_text.empty())
    d.kit.parse_error = "run.h5 holds no scene_text attribute";
  else
    read_scene(d.scene_text, d, specs);
  // Sensors as run.h5 describes them (their kind, element and quantity).
  {
    const std::vector<std::string> names = r.sensor_names(), on = r.sensor_strings("targets"),
                                   what = r.sensor_strings("quantities");
    for (size_t i = 0; i < names.size(); ++i)
      d.kit.sensors.push_back({names[i], i < on.size() ? on[i] : "", i < what.size() ? what[i] : ""});
  }
  read_kit_rows(s, d);
  if (d.scene_name.empty()) d.scene_name = fs::path(d.scene_path.empty() ? run_dir : d.scene_path).stem().string();

  // Phases.
  const nlohmann::json& sp = s["phases"];
  for (const auto& p : sp) {
    PhaseRow row;
    row.name = jstr(p, "name");
    row.type = jstr(p, "type");
    row.t_start = jnum(p, "t_start").value_or(0);
    row.t_end = jnum(p, "t_end").value_or(0);
    row.steps = p.value("steps", int64_t{0});
    row.energy = ledger(p.value("energy", nlohmann::json::object()));
    row.balance_error_rel = jnum(p.value("energy", nlohmann::json::object()), "balance_error_rel");
    row.max_deflection_m = jnum(p, "max_deflection_m");
    row.residual_height_m = jnum(p, "residual_height_m");
    row.residual_ratio = jnum(p, "residual_height_ratio");
    row.boulder_stopped = jbool(p, "boulder_stopped");
    row.dt_s = jnum(p, "dt_s");
    row.dt_max_s = jnum(p, "dt_max_s");
    if (p.contains("relaxation") && p["relaxation"].is_object()) row.step_ratio = jnum(p["relaxation"], "step_ratio");
    d.phases.push_back(row);
  }
  const std::vector<PhaseRecord> table = r.phases();
  if (table.size() != d.phases.size())
    d.notes.push_back("run.h5 lists " + std::to_string(table.size()) + " phases and summary.json " +
                      std::to_string(d.phases.size()) + ": the two files may not come from the same run.");

  // The test.
  int n_impacts = 0;
  for (const PhaseRow& p : d.phases) n_impacts += p.type == "impact";
  std::string preset;
  if (d.kit.protocol.rfind("[test] preset, protocol MEL", 0) == 0) preset = "MEL";
  if (d.kit.protocol.rfind("[test] preset, protocol SEL", 0) == 0) preset = "SEL";
  if (!o.test.empty()) {
    d.test = o.test;
    d.test_source = "requested (--test " + o.test + ")";
    if (!preset.empty() && preset != o.test)
      d.notes.push_back("The scene text's [test] preset says " + preset + "; the run is reported as " + o.test +
                        " (the protocol was set when the run was made or the dossier written): the checks follow " +
                        o.test + ".");
  } else if (!preset.empty()) {
    d.test = preset;
    d.test_source = "the scene's [test] preset";
  } else {
    d.test = "";
    d.test_source = "no [test] preset: a custom protocol, every launch checked as an MEL launch would be";
  }
  if (d.test == "SEL" && n_impacts != 2)
    d.notes.push_back("An SEL test has two launches; this run has " + std::to_string(n_impacts) + ".");
  if (d.test == "MEL" && n_impacts != 1)
    d.notes.push_back("An MEL test has one launch; this run has " + std::to_string(n_impacts) + ".");
  d.test_label = d.test == "MEL" ? "MEL (maximum energy level): one launch"
                 : d.test == "SEL"
                     ? "SEL (service energy level): two launches, the block removed in between, no maintenance"
                     : "custom protocol (" + std::to_string(n_impacts) + (n_impacts == 1 ? " launch)" : " launches)");

  // Frames: phases, pre-test frame, histories.
  int first_impact = -1;
  for (size_t i = 0; i < d.phases.size(); ++i)
    if (d.phases[i].type == "impact") {
      first_impact = static_cast<int>(i);
      break;
    }
  std::vector<int> fphase(r.n_frames());
  for (int k = 0; k < r.n_frames(); ++k) fphase[k] = r.frame_phase(k);
  const int ref = pretest_frame(fphase, first_impact);
  d.hist = compute_histories(r, d.direction, ref);

  // Sensors.
  {
    const std::vector<std::string> names = r.sensor_names();
    const std::vector<double> st = r.sensor_times();
    for (int i = 0; i < static_cast<int>(names.size()); ++i) {
      SensorSeries ss;
      ss.name = names[i];
      ss.t = st;
      ss.v = r.sensor_series(i);
      ss.t.resize(std::min(ss.t.size(), ss.v.size()));
      ss.v.resize(ss.t.size());
      d.sensors.push_back(std::move(ss));
    }
    // Forces as a laboratory reports them: through the channel filter, when the sensor
    // rate can carry the class (else raw, and the dossier says so).
    const double cfc = d.etag.force_cfc, dt = d.force_rate > 0 ? 1 / d.force_rate : 0;
    d.force_cfc = measures::cfc_possible(dt, cfc) ? cfc : 0;
    for (SensorSeries& ss : d.sensors) ss.vf = d.force_cfc > 0 ? measures::cfc_filter(ss.v, dt, cfc) : ss.v;
  }

  // Geometry.
  Geometry& g = d.geo;
  g.segments = r.segments();
  for (const std::string& k : r.segment_kind_name())
    g.segment_kind.push_back(k == "sliding_cable" ? 1 : k == "ring_net" ? 2 : k == "dissipator" ? 3 : 0);
  g.posts = r.post_nodes();
  g.anchors = r.anchor_nodes();
  g.node_names = r.node_names();
  const std::vector<BodyShapeRecord> shapes = r.body_shapes();
  for (const BodyShapeRecord& b : shapes) {
    Geometry::Body gb;
    gb.name = b.name;
    gb.kind = b.kind;
    gb.radius = b.radius;
    for (const Vec3& v : b.vertices) gb.vertices.push_back({v.x(), v.y(), v.z()});
    g.bodies.push_back(gb);
  }
  g.pretest = shape_at(r, ref);
  {
    // Device k is the k-th segment of kind "dissipator" (one per device, in build order,
    // the order of the kit rows).
    const std::vector<std::string> kind = r.segment_kind_name();
    size_t k = 0;
    for (size_t e = 0; e < g.segments.size() && e < kind.size(); ++e)
      if (kind[e] == "dissipator" && k < d.kit.devices.size()) g.devices.push_back({d.kit.devices[k++], g.segments[e]});
  }
  // Blocks: mass and shape as the run has them.
  for (BlockInfo& b : d.blocks)
    for (size_t i = 0; i < shapes.size(); ++i)
      if (shapes[i].name == b.name) {
        b.index = static_cast<int>(i);
        b.mass = shapes[i].mass;
        const double v = polyhedron_volume(shapes[i]);
        if (v > 0) b.volume_m3 = v, b.density = b.mass / v;
      }

  // Launches: an impact phase, the phases with the block still in (the last one is the
  // hold), and the first phase without it (the removal).
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int launch_no = 0;
  for (size_t i = 0; i < sp.size(); ++i) {
    if (d.phases[i].type != "impact") continue;
    Launch L;
    L.number = ++launch_no;
    L.impact = static_cast<int>(i);
    L.hold = L.impact;
    for (size_t j = i + 1; j < sp.size() && d.phases[j].type != "impact"; ++j) {
      if (d.phases[j].boulder_stopped.has_value()) {
        if (L.removal < 0) L.hold = static_cast<int>(j);
      } else if (L.removal < 0) {
        L.removal = static_cast<int>(j);
      }
    }
    const nlohmann::json& pi = sp[L.impact];
    const nlohmann::json& ph = sp[L.hold];
    L.impact_name = d.phases[L.impact].name;
    L.hold_name = d.phases[L.hold].name;
    if (L.removal >= 0) L.removal_name = d.phases[L.removal].name;
    L.t_start = d.phases[L.impact].t_start;
    L.t_end = d.phases[L.impact].t_end;
    L.t_hold_end = d.phases[L.hold].t_end;
    const double dur = std::max(L.t_end - L.t_start, 1e-6);
    L.window_t0 = std::max(0.0, L.t_start - 0.02 * dur);
    L.window_t1 = std::min(std::max(L.t_hold_end, L.t_end), L.t_end + 0.5 * dur);
    L.level = d.test;
    if (d.test == "MEL")
      L.label = n_impacts == 1 ? "MEL launch" : "MEL launch " + std::to_string(L.number);
    else if (d.test == "SEL")
      L.label = "SEL launch " + std::to_string(L.number);
    else
      L.label = "Launch " + std::to_string(L.number);

    // Conditions.
    // A [test] preset launches the same way every time (the run may have more launches than
    // the scene text says when the protocol was overridden, as netfall certify does).
    if (static_cast<size_t>(L.number - 1) < specs.size())
      L.spec = specs[L.number - 1];
    else if (!specs.empty() && d.kit.protocol.rfind("[test]", 0) == 0)
      L.spec = specs.back();
    for (const BlockInfo& b : d.blocks)
      if (b.name == L.spec.boulder) L.block = b;
    const double m = L.block.mass;
    if (L.spec.speed)
      L.speed_scene = L.spec.speed, L.energy_scene_J = 0.5 * m * *L.spec.speed * *L.spec.speed;
    else if (L.spec.energy_J && m > 0)
      L.energy_scene_J = L.spec.energy_J, L.speed_scene = std::sqrt(2 * *L.spec.energy_J / m);
    L.impact_point = L.spec.has_target ? L.spec.target : L.spec.position;
    // The energy the launch brought (ledger 'external'), less the potential energy of the
    // block at launch (a waiting block is inactive: the ledger counts no potential energy
    // for it; a block still in the scene had its own): the block's kinetic energy at launch.
    const bool gravity_on = std::find(d.effects.begin(), d.effects.end(), "gravity") != d.effects.end();
    {
      const double ext1 =
          d.phases[L.impact].energy.count("external_J") ? d.phases[L.impact].energy.at("external_J") : nan;
      const double ext0 = L.impact > 0 && d.phases[L.impact - 1].energy.count("external_J")
                              ? d.phases[L.impact - 1].energy.at("external_J")
                              : 0.0;
      const bool active_before = L.impact > 0 && d.phases[L.impact - 1].boulder_stopped.has_value();
      int kb = -1, kf = -1;
      for (int k = 0; k < r.n_frames(); ++k) {
        if (fphase[k] < L.impact) kb = k;
        if (fphase[k] == L.impact) {
          kf = k;
          break;
        }
      }
      if (std::isfinite(ext1) && L.block.index >= 0 && kf >= 0 && m > 0) {
        const Vec3 gv = gravity_on ? Vec3(d.gravity[0], d.gravity[1], d.gravity[2]) : Vec3::Zero();
        const Vec3 xf = r.body_position(kf)[L.block.index];
        const double u_after = -m * gv.dot(xf);
        const double u_before = active_before && kb >= 0 ? -m * gv.dot(r.body_position(kb)[L.block.index]) : 0.0;
        const double ke = (ext1 - ext0) - (u_after - u_before);
        if (ke > 0) L.energy_ledger_J = ke, L.speed_ledger = std::sqrt(2 * ke / m);
      }
    }
    const Opt fc_abs = jnum(pi, "first_contact_s");
    L.contact_at_launch = fc_abs && *fc_abs - L.t_start <= 3 * std::max(d.dt, 1e-9) + 1e-12;
    const bool differ = L.energy_scene_J && L.energy_ledger_J &&
                        std::fabs(*L.energy_ledger_J / std::max(*L.energy_scene_J, 1e-9) - 1) > 0.02;
    if (differ && L.contact_at_launch) {
      L.energy_J = *L.energy_scene_J;
      L.speed = L.speed_scene.value_or(0);
      L.energy_note =
          "The block touched the kit at the launch instant (first contact " +
          fmt::fixed((*fc_abs - L.t_start) * 1e3, 3) +
          " ms after the launch): the launch position overlaps the deformed barrier, so the energy the launch "
          "brought includes contact energy and cannot confirm the scene's value, which is used.";
    } else if (differ) {
      L.energy_note =
          "The scene text gives " + fmt::kJ(*L.energy_scene_J) + " but the run's energy ledger implies " +
          fmt::kJ(*L.energy_ledger_J) +
          " (the run was probably made with --set overrides, which run.h5 does not store): the ledger value is used.";
      L.energy_J = *L.energy_ledger_J;
      L.speed = *L.speed_ledger;
    } else if (L.energy_scene_J) {
      L.energy_J = *L.energy_scene_J;
      L.speed = L.speed_scene.value_or(0);
    } else if (L.energy_ledger_J) {
      L.energy_J = *L.energy_ledger_J;
      L.speed = *L.speed_ledger;
      L.energy_note = "The scene text does not state this launch: its energy comes from the run's ledger.";
    }
    if (L.contact_at_launch && L.energy_note.empty())
      L.energy_note = "The block touched the kit at the launch instant: the launch position overlaps the barrier.";
    if (L.contact_at_launch)
      d.notes.push_back(L.label + ": the block touched the kit at the launch instant (first contact " +
                        fmt::fixed((*fc_abs - L.t_start) * 1e3, 3) +
                        " ms after the launch); the launch gap is measured from the undeformed target, so the deformed "
                        "barrier overlaps the block and the impact is not a clean launch.");

    // Results.
    if (const Opt fc = jnum(pi, "first_contact_s")) L.first_contact_s = fc;
    L.braking_time_s = jnum(pi, "braking_time_s");
    L.travel_m = jnum(pi, "boulder_travel_m");
    L.max_deflection_m = std::max(jnum(pi, "max_deflection_m").value_or(0), jnum(ph, "max_deflection_m").value_or(0));
    L.phase_max_deflection_m = jnum(pi, "phase_max_deflection_m").value_or(L.max_deflection_m);
    L.residual_deflection_m = jnum(ph, "residual_deflection_m").value_or(0);
    L.h_nominal_m = jnum(pi, "nominal_height_m");
    L.h_residual_m = jnum(ph, "residual_height_m");
    L.h_ratio = jnum(ph, "residual_height_ratio");
    if (L.removal >= 0) {
      L.h_removed_m = jnum(sp[L.removal], "residual_height_m");
      L.h_removed_ratio = jnum(sp[L.removal], "residual_height_ratio");
    }
    L.h_min_m = jnum(pi, "min_height_m");
    L.h_min_ratio = jnum(pi, "min_height_ratio");
    L.boulder_speed_end = jnum(ph, "boulder_speed_m_s");
    L.stopped = jbool(ph, "boulder_stopped");
    L.passed = jbool(ph, "boulder_passed");
    L.fate = block_fate(L, d.etag);
    L.relaxed_hold = L.hold > L.impact && d.phases[L.hold].step_ratio.has_value();
    // A residual height is classified only with the block at rest in the net.
    const bool at_rest = L.fate == BlockFate::kHeld || L.fate == BlockFate::kUnknown;
    if (L.h_ratio && at_rest) L.category = height_category(d.etag, *L.h_ratio);
    // Every cable's and anchor's largest force over the impact and its hold.
    {
      std::map<std::string, size_t> at;  // kind/name -> index in L.elements
      for (int ph = L.impact; ph <= L.hold; ++ph)
        if (sp[ph].contains("element_peaks"))
          for (const auto& e : sp[ph]["element_peaks"]) {
            ElementPeak pk{jstr(e, "kind"), jstr(e, "quantity"), jstr(e, "name"), jnum(e, "peak_N").value_or(0),
                           jnum(e, "t_s").value_or(0)};
            const std::string key = pk.kind + "/" + pk.name;
            auto it = at.find(key);
            if (it == at.end())
              at[key] = L.elements.size(), L.elements.push_back(pk);
            else if (pk.peak_N > L.elements[it->second].peak_N)
              L.elements[it->second] = pk;
          }
      std::stable_sort(L.elements.begin(), L.elements.end(),
                       [](const ElementPeak& a, const ElementPeak& b) { return a.peak_N > b.peak_N; });
    }
    // Sensor peaks over the launch (impact start to hold end), from the series.
    for (const SensorSeries& ss : d.sensors) {
      SensorPeak pk;
      pk.name = ss.name;
      double best = -1;
      for (size_t k = 0; k < ss.t.size(); ++k)
        if (ss.t[k] >= L.t_start && ss.t[k] <= L.t_hold_end) {
          if (ss.vf[k] > best) best = ss.vf[k], pk.t_peak_s = ss.t[k];
          pk.peak_raw_N = std::max(pk.peak_raw_N, ss.v[k]);
        }
      if (best < 0) {
        for (const nlohmann::json* p : {&pi, &ph})
          if (p->contains("sensors") && (*p)["sensors"].contains(ss.name))
            best = std::max(best, jnum((*p)["sensors"][ss.name], "max_tension_N").value_or(0));
        pk.t_peak_s = nan;
      }
      pk.peak_N = std::max(best, 0.0);
      if (!std::isfinite(pk.t_peak_s)) pk.peak_raw_N = pk.peak_N;  // from the summary: raw
      L.sensors.push_back(pk);
    }
    if (ph.contains("device_details") && ph["device_details"].is_object())
      for (auto it = ph["device_details"].begin(); it != ph["device_details"].end(); ++it) {
        DeviceResult dv;
        dv.name = it.key();
        const auto& v = it.value();
        dv.elongation_m = jnum(v, "elongation_m").value_or(0);
        dv.peak_m = jnum(v, "peak_elongation_m").value_or(dv.elongation_m);
        dv.dissipated_J = jnum(v, "dissipated_J").value_or(0);
        dv.stroke_m = jnum(v, "stroke_m");
        dv.stroke_used = jnum(v, "stroke_used");
        dv.broken = jbool(v, "broken").value_or(false);
        // Elongation during this launch: from the state before the impact.
        double before = 0;
        if (L.impact > 0 && sp[L.impact - 1].contains("device_details") &&
            sp[L.impact - 1]["device_details"].contains(dv.name))
          before = jnum(sp[L.impact - 1]["device_details"][dv.name], "elongation_m").value_or(0);
        dv.phase_elongation_m = dv.elongation_m - before;
        L.devices.push_back(dv);
      }
    // Keep the scene's order of devices (the summary sorts names).
    std::stable_sort(L.devices.begin(), L.devices.end(), [&](const DeviceResult& a, const DeviceResult& b) {
      auto pos = [&](const std::string& n) {
        return static_cast<size_t>(std::find(d.kit.devices.begin(), d.kit.devices.end(), n) - d.kit.devices.begin());
      };
      return pos(a.name) < pos(b.name);
    });
    L.energy_split = energy_split(sp, L, &L.energy_in_J);
    for (int pidx = L.impact; pidx <= L.hold; ++pidx) {
      const nlohmann::json& p = sp[pidx];
      if (!p.contains("posts") || !p["posts"].is_object()) continue;
      for (auto it = p["posts"].begin(); it != p["posts"].end(); ++it) {
        auto f = std::find_if(L.posts.begin(), L.posts.end(), [&](const PostResult& x) { return x.name == it.key(); });
        if (f == L.posts.end()) {
          L.posts.push_back({it.key(), 0, 0, 0, false});
          f = L.posts.end() - 1;
        }
        f->max_compression_N = std::max(f->max_compression_N, jnum(it.value(), "max_compression_N").value_or(0));
        f->P_cr_N = jnum(it.value(), "P_cr_N").value_or(f->P_cr_N);
        f->utilisation = f->P_cr_N > 0 ? f->max_compression_N / f->P_cr_N : 0;
        f->buckling = f->buckling || jbool(it.value(), "buckling").value_or(false);
      }
    }
    for (int pidx = L.impact; pidx <= L.hold; ++pidx) {
      const nlohmann::json& p = sp[pidx];
      if (const Opt rp = jnum(p, "ring_peak_tension_N")) L.ring_peak_N = std::max(L.ring_peak_N.value_or(0), *rp);
      if (const Opt ru = jnum(p, "ring_ultimate_N")) L.ring_ultimate_N = ru;
      if (p.contains("rings_broken") && p["rings_broken"].is_number_integer())
        L.rings_broken = p["rings_broken"].get<int>();
      if (p.contains("clips_broken") && p["clips_broken"].is_number_integer())
        L.clips_broken = p["clips_broken"].get<int>();
    }
    if (L.rings_broken) {
      int before = 0;
      if (L.impact > 0 && sp[L.impact - 1].contains("rings_broken") &&
          sp[L.impact - 1]["rings_broken"].is_number_integer())
        before = sp[L.impact - 1]["rings_broken"].get<int>();
      L.rings_broken_launch = *L.rings_broken - before;
    }

    // Key frames.
    int k_contact = -1, k_max = -1, k_res = -1;
    double emax = -1;
    for (int k = 0; k < r.n_frames(); ++k) {
      const int p = fphase[k];
      if (p == L.impact && k_contact < 0 && L.first_contact_s && d.hist.t[k] >= *L.first_contact_s - 1e-9)
        k_contact = k;
      if (p >= L.impact && p <= L.hold && d.hist.elongation[k] > emax) emax = d.hist.elongation[k], k_max = k;
      if (p == L.hold) k_res = k;
    }
    if (k_contact >= 0) L.key_frames.push_back({"first contact", k_contact, d.hist.t[k_contact], ""});
    if (k_max >= 0) L.key_frames.push_back({"maximum elongation", k_max, d.hist.t[k_max], ""});
    if (k_res >= 0) L.key_frames.push_back({"residual state", k_res, d.hist.t[k_res], ""});
    for (const KeyFrame& kf : L.key_frames)
      if (!g.frames.count(kf.frame)) g.frames[kf.frame] = shape_at(r, kf.frame);
    d.launches.push_back(std::move(L));
  }
  if (specs.size() > d.launches.size() && d.status != "completed")
    d.notes.push_back("The scene plans " + std::to_string(specs.size()) + " launches; the run stopped after " +
                      std::to_string(d.launches.size()) + ".");

  // Rendered frames (viz): the given PNGs, else the key frames certify rendered
  // (DIR/key_frames/*.png) and the series of netfall render (DIR/frames/*.png).
  std::vector<std::string> pngs = o.key_frames;
  for (const char* sub : {"key_frames", "frames"}) {
    if (!o.key_frames.empty() || !fs::is_directory(fs::path(run_dir) / sub, ec)) continue;
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(fs::path(run_dir) / sub, ec))
      if (e.path().extension() == ".png") found.push_back(e.path().string());
    std::sort(found.begin(), found.end());
    pngs.insert(pngs.end(), found.begin(), found.end());
  }
  for (const std::string& p : pngs)
    if (!fs::is_regular_file(p, ec)) throw std::runtime_error(p + ": key frame image not found");
  d.rendered = pngs;
  if (!pngs.empty()) {
    std::vector<std::pair<int, std::string>> numbered;
    for (const std::string& p : pngs) numbered.push_back({frame_number(p), p});
    for (Launch& L : d.launches)
      for (KeyFrame& kf : L.key_frames)  // the frame itself or none: a neighbour would show another instant
        for (const auto& [n, p] : numbered)
          if (n == kf.frame && kf.image.empty()) kf.image = p;
  }

  evaluate_checks(d);
  return d;
}

}  // namespace nf::report
