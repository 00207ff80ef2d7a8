#include "scene/scene.h"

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
  s.finish();

  Table out = root.table("output");
  b.m.output.frame_rate = out.number("frame_rate", 500, Range::open_closed(0, 1e7));  // [Hz]
  b.m.output.force_rate = out.number("force_rate", 10000, Range::open_closed(0, 1e7));  // [Hz]
  b.m.output.element_force_rate = out.number("element_force_rate", 0, Range::closed(0, 1e7));
  out.finish();
  return o;
}

void read_phases(Table& root, ModelBuilder& b) {
  for (Table& t : root.tables("phase")) {
    Phase p;
    p.name = t.req_string("name");
    b.claim_name(t, "name", "phase", p.name);
    const std::string type = t.choice("type", "dynamic", {"dynamic", "equilibrium"});
    p.type = type == "equilibrium" ? PhaseType::kEquilibrium : PhaseType::kDynamic;
    p.duration = t.req_number("duration", Range::open_closed(0, 1e6));  // [s]
    // Damping belongs to equilibrium phases only; a dynamic phase stays undamped.
    if (p.type == PhaseType::kEquilibrium) {
      p.damping = t.number("damping", 0, Range::non_negative());       // [1/s]
      p.residual_tol = t.number("residual_tol", 0, Range::closed(0, 1));  // [-]
    }
    t.finish();
    b.m.phases.push_back(p);
  }
  if (b.m.phases.empty())
    root.error("phase", "a scene needs at least one [[phase]] (name, duration [s])");
}

void read_sensors(Table& root, ModelBuilder& b) {
  for (Table& t : root.tables("sensor")) {
    const std::string name = t.req_string("name");
    const bool on_cable = t.has("cable"), on_anchor = t.has("anchor");
    if (on_cable == on_anchor) {
      t.error("cable", "a sensor names exactly one of 'cable' (with 'segment') or 'anchor'");
      t.string("cable", "");
      t.string("anchor", "");
      t.integer("segment", 0, -1000000, 1000000);
      t.finish();
      continue;
    }
    if (on_cable) {
      const std::string cname = t.req_string("cable");
      const int seg = t.integer("segment", 0, -1000000, 1000000);
      t.finish();
      // A plain cable (bars) or a sliding one (segments).
      int ci = -1, si = -1;
      for (int c = 0; c < static_cast<int>(b.m.cables.size()); ++c)
        if (b.m.cables[c].name == cname) ci = c;
      for (int c = 0; c < b.m.sliding.size(); ++c)
        if (b.m.sliding.name[c] == cname) si = c;
      if (ci < 0 && si < 0) {
        t.error("cable", "unknown cable " + quoted(cname));
        continue;
      }
      const int nseg = ci >= 0 ? b.m.cables[ci].n_bars : b.m.sliding.count[si];
      const int k = seg < 0 ? nseg + seg : seg;
      if (k < 0 || k >= nseg) {
        t.error("segment", "cable " + quoted(cname) + " has segments 0.." + std::to_string(nseg - 1) +
                               " (negative counts from the end), got " + std::to_string(seg));
        continue;
      }
      if (!b.claim_name(t, "name", "sensor", name)) continue;
      b.m.sensors.kind.push_back(ci >= 0 ? SensorKind::kBarTension : SensorKind::kSlidingTension);
      b.m.sensors.index.push_back(ci >= 0 ? b.m.cables[ci].first_bar + k : b.m.sliding.first[si] + k);
    } else {
      const std::string aname = t.req_string("anchor");
      t.finish();
      int ai = -1;
      for (int a = 0; a < b.m.anchors.size(); ++a)
        if (b.m.anchors.name[a] == aname) ai = a;
      if (ai < 0) {
        t.error("anchor", "unknown anchor " + quoted(aname));
        continue;
      }
      if (!b.claim_name(t, "name", "sensor", name)) continue;
      b.m.sensors.kind.push_back(SensorKind::kAnchorReaction);
      b.m.sensors.index.push_back(ai);
    }
    b.m.sensors.name.push_back(name);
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

}  // namespace nf::scene
