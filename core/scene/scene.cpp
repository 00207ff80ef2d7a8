#include "scene/scene.h"

#include <cmath>

#include "components/clip.h"
#include "components/dissipator.h"

namespace nf::scene {

SolverOptions read_solver(Table& root, ModelBuilder& b) {
  Table meta = root.table("meta");
  meta.string("name", "");
  meta.string("description", "");
  meta.finish();

  SolverOptions o;
  Table s = root.table("solver");
  b.m.dt = s.req_number("dt", Range::open_closed(0, 1));  // [s]
  o.dt_where = s.where("dt");
  b.m.gravity = s.vec3("gravity", Vec3(0, 0, -9.81), Range::closed(-1000, 1000));  // [m/s^2]
  o.allow_dt_above_critical = s.boolean("allow_dt_above_critical", false);
  b.m.instability_energy_rel = s.number("instability_energy_rel", 0.25, Range::open_closed(0, 100));
  // [s] selective mass scaling up to this critical step (absent: none).
  if (s.has("mass_scaling_dt")) o.mass_scaling_dt = s.req_number("mass_scaling_dt", Range::open_closed(0, 1));
  // [-] capstan residual accepted by the sliding-cable solve, relative to the cable's peak
  // tension (the solve is exact to round-off at the default).
  b.m.sliding.tolerance = s.number("sliding_tolerance", 1e-10, Range::closed(0, 0.1));
  b.m.perturbation = s.number("perturbation", 0, Range::closed(0, 1e-3));  // [m]
  s.finish();

  Table out = root.table("output");
  b.m.output.frame_rate = out.number("frame_rate", 500, Range::open_closed(0, 1e7));       // [Hz]
  b.m.output.force_rate = out.number("force_rate", 10000, Range::open_closed(0, 1e7));     // [Hz]
  b.m.output.max_bytes = 1e9 * out.number("max_size_gb", 20, Range::open_closed(0, 1e6));  // [GB] -> [B]
  b.m.output.where = out.where("max_size_gb");
  out.finish();
  return o;
}

namespace {

int boulder_ref(Table& t, std::string_view key, const ModelBuilder& b, const std::string& name) {
  for (int i = 0; i < b.m.bodies.size(); ++i)
    if (b.m.bodies.name[i] == name) return i;
  if (!b.is_failed("boulder", name)) t.error(key, "unknown boulder " + quoted(name));
  return -1;
}

// The launch keys of a phase whose boulder is unknown: read (their own errors stand) so
// that they are not also called unknown keys.
void skip_launch(Table& t) {
  for (const char* k : {"position", "velocity", "target", "direction"}) t.vec3(k, Vec3::Zero());
  for (const char* k : {"speed", "energy", "gap"}) t.number(k, 0);
}

// Launch of an impact phase: either position + velocity, or target + direction + speed or
// energy (+ gap: the distance from the boulder's hull to the target when launched).
void read_launch(Table& t, const ModelBuilder& b, Phase& p, const Vec3& gravity) {
  const std::string bn = t.req_string("boulder");
  p.boulder = boulder_ref(t, "boulder", b, bn);
  p.stop_speed = t.number("stop_speed", 0, Range::non_negative());  // [m/s]
  p.driven = t.boolean("driven", false);
  if (p.driven && p.stop_speed > 0) t.error("stop_speed", "a driven boulder keeps its speed: give no stop_speed");
  if (p.boulder < 0) return skip_launch(t);
  const double mass = b.m.bodies.mass[p.boulder];
  const double radius = b.m.bodies.shape[p.boulder].bound_radius;
  if (t.has("position") || t.has("velocity")) {
    p.launch_position = t.req_vec3("position");                              // [m]
    p.launch_velocity = t.req_vec3("velocity", Range::closed(-1000, 1000));  // [m/s] each component
    return;
  }
  const Vec3 target = t.req_vec3("target");  // [m] point of impact on the net
  Vec3 dir = t.vec3("direction", gravity.norm() > 0 ? Vec3(gravity.normalized()) : Vec3(-Vec3::UnitZ()));
  if (!(dir.norm() > 0)) {
    t.error("direction", "expected a non-zero vector");
    dir = -Vec3::UnitZ();
  }
  dir.normalize();
  double speed = 0;
  if (t.has("energy") == t.has("speed")) {
    t.error("speed", "an impact gives exactly one of 'speed' [m/s] or 'energy' [J]");
    t.number("speed", 0);
    t.number("energy", 0);
  } else if (t.has("energy")) {
    speed = std::sqrt(2 * t.req_number("energy", Range::open_closed(0, 1e10)) / mass);  // [J] E = m v^2 / 2
  } else {
    speed = t.req_number("speed", Range::open_closed(0, 1000));  // [m/s]
  }
  const double gap = t.number("gap", 0.05, Range::non_negative());  // [m]
  p.launch_position = target - dir * (radius + gap);
  p.launch_velocity = dir * speed;
}

// [-] Default relaxation step, as a fraction of the estimated critical step: the estimate
// is a bound (Gershgorin), and the margin covers the cables that slide between two checks.
// Measured: barrier A's equilibrium takes 50,600 / 36,000 / 30,000 / 29,300 steps at 0.5 /
// 0.7 / 0.8 / 0.9 (the same residual height to 0.5 mm); barrier B's SEL 169 s at 0.7, 155 s
// at 0.8.
constexpr double kRelaxStepRatio = 0.8;

// An equilibrium's step_ratio (t: a [[phase]] or the [test] preset).
double read_step_ratio(Table& t, bool kinetic_damping) {
  const double r = t.number("step_ratio", kinetic_damping ? kRelaxStepRatio : 0, Range::closed(0, 0.9));  // [-]
  if (r > 0 && !kinetic_damping)
    t.error("step_ratio", "a relaxation step needs kinetic_damping = true (viscous damping is dynamics)");
  return r;
}

}  // namespace

void read_phases(Table& root, ModelBuilder& b) {
  Table test = root.table("test");
  const bool preset = test.present();
  auto removals = [&](Table& t, Phase& p) {
    if (!t.has("remove")) return;
    for (const std::string& n : t.req_string_list("remove", 0)) {
      const int i = boulder_ref(t, "remove", b, n);
      if (i >= 0) p.remove.push_back(i);
    }
  };
  for (Table& t : root.tables("phase")) {
    if (preset) t.error("name", "[[phase]] tables and a [test] preset exclude each other");
    Phase p;
    p.name = t.req_string("name");
    b.claim_name(t, "name", "phase", p.name);
    const std::string type = t.choice("type", "dynamic", {"dynamic", "equilibrium", "impact"});
    p.type = type == "equilibrium" ? PhaseType::kEquilibrium
             : type == "impact"    ? PhaseType::kImpact
                                   : PhaseType::kDynamic;
    p.duration = t.req_number("duration", Range::open_closed(0, 1e6));  // [s]
    removals(t, p);
    // Rayleigh damping in any phase (none by default); a relaxation's kinetic damping in
    // equilibria.
    p.damping = t.number("damping", 0, Range::non_negative());                    // [1/s]
    p.stiffness_damping = t.number("stiffness_damping", 0, Range::closed(0, 1));  // [s]
    if (p.type == PhaseType::kEquilibrium) {
      p.residual_tol = t.number("residual_tol", 0, Range::closed(0, 1));  // [-]
      p.kinetic_damping = t.boolean("kinetic_damping", false);
      p.step_ratio = read_step_ratio(t, p.kinetic_damping);
      if (p.kinetic_damping && p.stiffness_damping > 0)
        t.error("stiffness_damping",
                "a relaxation (kinetic_damping = true) takes no stiffness-proportional damping: "
                "it runs on its own step, which the damping would make unstable");
    }
    if (p.type == PhaseType::kImpact) read_launch(t, b, p, b.m.gravity);
    t.finish();
    b.m.phases.push_back(p);
  }
  if (preset) {
    // Certification presets (ETAG 27): MEL one launch; SEL two at a third of the energy
    // with the block removed in between and no maintenance; or N repeated launches.
    const std::string proto = test.choice("protocol", "MEL", {"MEL", "SEL", "repeat"});
    const int launches = proto == "MEL" ? 1 : proto == "SEL" ? 2 : test.integer("launches", 15, 1, 1000);
    const bool remove = proto == "SEL" || (proto == "repeat" && test.boolean("removal", true));
    Phase eq;
    eq.type = PhaseType::kEquilibrium;
    eq.residual_tol = test.number("residual_tol", 1e-3, Range::closed(0, 1));  // [-]
    eq.kinetic_damping = test.boolean("kinetic_damping", true);
    // Mass-proportional damping only slows a relaxation down (docs/procedures.md); without
    // kinetic damping it is what brings the barrier to rest.
    eq.damping = test.number("damping", eq.kinetic_damping ? 0.0 : 2.0, Range::non_negative());  // [1/s]
    eq.step_ratio = read_step_ratio(test, eq.kinetic_damping);
    const double t_eq = test.number("equilibrium_time", 2.0, Range::open_closed(0, 1e4));  // [s]
    const double t_imp = test.number("impact_time", 0.4, Range::open_closed(0, 1e4));      // [s]
    const double t_hold = test.number("hold_time", 3.0, Range::open_closed(0, 1e4));       // [s]
    const double t_rem = test.number("removal_time", 3.0, Range::open_closed(0, 1e4));     // [s]
    Phase imp;
    imp.type = PhaseType::kImpact;
    imp.duration = t_imp;
    read_launch(test, b, imp, b.m.gravity);
    // The energy (or speed) is each launch's: an SEL scene gives the SEL energy, E_MEL / 3.
    test.finish();
    Phase e0 = eq;
    e0.name = "equilibrium";
    e0.duration = t_eq;
    b.m.phases.push_back(e0);
    for (int k = 1; k <= launches; ++k) {
      const std::string sfx = launches > 1 ? "_" + std::to_string(k) : "";
      Phase i = imp;
      i.name = "impact" + sfx;
      b.m.phases.push_back(i);
      Phase h = eq;
      h.name = "hold" + sfx;  // equilibrium with the block in the net
      h.duration = t_hold;
      b.m.phases.push_back(h);
      if (remove && (k < launches || proto == "SEL")) {
        Phase r = eq;
        r.name = "removal" + sfx;  // equilibrium after taking the block out
        r.duration = t_rem;
        if (imp.boulder >= 0) r.remove.push_back(imp.boulder);
        b.m.phases.push_back(r);
      }
    }
  }
  if (b.m.phases.empty())
    root.error("phase", "a scene needs at least one [[phase]] (name, duration [s]) or a [test] preset");
}

// [measures]: the cables whose distance is the barrier height, the impacted module.
void read_measures(Table& root, ModelBuilder& b) {
  Table t = root.table("measures");
  if (!t.present()) return;
  MeasureSpec& ms = b.m.measures;
  auto chains = [&](const char* key, std::vector<std::vector<int>>& out) {
    if (!t.has(key)) return;
    for (const std::string& n : t.req_string_list(key, 1)) {
      std::vector<int> chain;
      for (const CableInfo& c : b.m.cables)
        if (c.name == n) chain = c.nodes;
      for (int c = 0; c < b.m.sliding.size(); ++c)
        if (b.m.sliding.name[c] == n) {
          const int f = b.m.sliding.first[c];
          for (int k = 0; k < b.m.sliding.count[c]; ++k) chain.push_back(b.m.sliding.n0[f + k]);
          chain.push_back(b.m.sliding.n1[f + b.m.sliding.count[c] - 1]);
        }
      if (chain.empty())
        t.error(key, "unknown cable " + quoted(n));
      else
        out.push_back(chain);
    }
  };
  chains("upper", ms.upper);
  chains("lower", ms.lower);
  if (t.has("span")) {
    const std::vector<std::string> span = t.req_string_list("span", 2);
    if (span.size() == 2) {
      ms.span_a = b.node_ref(t, "span", span[0]);
      ms.span_b = b.node_ref(t, "span", span[1]);
    } else {
      t.error("span", "expected two point names (the ends of the impacted module)");
    }
  }
  const Vec3 d = t.vec3("direction", Vec3::Zero());
  ms.direction = d.norm() > 0 ? Vec3(d.normalized()) : Vec3::Zero();
  t.finish();
}

void read_sensors(Table& root, ModelBuilder& b) {
  // The keys that name an element, each answered by one or more kinds (registry order).
  const std::vector<ComponentKind>& kinds = component_kinds();
  std::vector<std::string> keys;
  for (const ComponentKind& k : kinds)
    if (k.sensor_key && std::find(keys.begin(), keys.end(), k.sensor_key) == keys.end()) keys.push_back(k.sensor_key);
  for (Table& t : root.tables("sensor")) {
    const std::string name = t.req_string("name");
    std::vector<std::string> given;
    for (const std::string& k : keys)
      if (t.has(k)) given.push_back(k);
    if (given.size() != 1) {
      std::string list;
      for (size_t i = 0; i < keys.size(); ++i)
        list += (i == 0 ? "" : i + 1 == keys.size() ? " or " : ", ") + ("'" + keys[i] + "'");
      t.error(given.empty() ? keys.front() : given[1], "a sensor names exactly one of " + list);
      continue;  // the table failed: its other keys are not reported
    }
    int kind = -1, index = -1;
    std::string target;
    for (int k = 0; k < static_cast<int>(kinds.size()) && index == -1; ++k)
      if (kinds[k].sensor_key && given[0] == kinds[k].sensor_key)
        index = kinds[k].sensor_find(b.m, t, target), kind = k;
    t.finish();
    if (index == -1 && !b.is_failed(given[0], t.string(given[0], "")))
      t.error(given[0], "unknown " + given[0] + " " + quoted(t.string(given[0], "")));
    if (index < 0) continue;
    if (!b.claim_name(t, "name", "sensor", name)) continue;
    b.m.sensors.kind.push_back(kind);
    b.m.sensors.index.push_back(index);
    b.m.sensors.name.push_back(name);
    b.m.sensors.target.push_back(target);
  }
}

uint32_t read_effect_switches(Table& root) {
  Table e = root.table("effects");
  uint32_t off = 0;
  for (const EffectInfo& info : kEffectTable)
    if (!e.boolean(info.name, true)) off |= info.bit;
  e.finish();
  return off;
}

void read_sensitivity(Table& root, ModelBuilder& b) {
  for (Table& t : root.tables("sensitivity")) {
    SensitivityCase c;
    c.name = t.req_string("name");
    c.basis = t.string("basis", "");
    c.sets = t.req_string_list("set");
    for (const std::string& s : c.sets) {
      const size_t eq = s.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == s.size())
        t.error("set", "expected overrides of the form key=value (the --set syntax), got \"" + s + "\"");
    }
    for (const SensitivityCase& o : b.m.sensitivity)
      if (o.name == c.name) t.error("name", "a second [[sensitivity]] named \"" + c.name + "\"");
    t.finish();
    if (!t.failed()) b.m.sensitivity.push_back(std::move(c));
  }
}

}  // namespace nf::scene
