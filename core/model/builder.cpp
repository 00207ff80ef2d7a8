#include "model/builder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "components/registry.h"
#include "components/sliding_cable.h"
#include "contact/contact.h"
#include "scene/scene.h"
#include "model/mass_scaling.h"
#include "model/stable_dt.h"

namespace nf {

int ModelBuilder::add_node(const std::string& name, const Vec3& x, double mass, NodeKind kind) {
  const int i = m.nodes.size();
  const std::string n = name.empty() ? "node[" + std::to_string(i) + "]" : name;
  m.nodes.mass.push_back(mass);
  m.nodes.x0.push_back(x);
  m.nodes.name.push_back(n);
  m.nodes.kind.push_back(kind);
  node_where_.push_back(origin_where_);
  node_key_.push_back(origin_key_);
  if (const auto [it, fresh] = node_index_.emplace(n, i); !fresh) clashes_.emplace_back(it->second, i);
  return i;
}

int ModelBuilder::find_node(const std::string& name) const {
  const auto it = node_index_.find(name);
  return it == node_index_.end() ? -1 : it->second;
}

int ModelBuilder::node_ref(Table& t, std::string_view key, const std::string& name) {
  const int i = find_node(name);
  if (i < 0)
    t.error(key, "unknown point " + quoted(name) + " (define it in a [[point]] table or use a generated node name)");
  return i;
}

bool ModelBuilder::add_group(const std::string& name, const std::vector<int>& nodes) {
  const std::string rev = name + ":rev";
  if (name.empty() || groups_.count(name) || groups_.count(rev) || find_node(name) >= 0 || find_node(rev) >= 0)
    return false;
  groups_.emplace(name, nodes);
  groups_.emplace(rev, std::vector<int>(nodes.rbegin(), nodes.rend()));
  return true;
}

const std::vector<int>* ModelBuilder::find_group(const std::string& name) const {
  const auto it = groups_.find(name);
  return it == groups_.end() ? nullptr : &it->second;
}

std::vector<int> ModelBuilder::route_ref(Table& t, std::string_view key, const std::vector<std::string>& names) {
  std::vector<int> out;
  bool ok = true;
  for (const std::string& n : names) {
    // A node first (names are unique across nodes and groups), then a group.
    if (const int i = find_node(n); i >= 0) {
      out.push_back(i);
    } else if (const std::vector<int>* g = find_group(n)) {
      out.insert(out.end(), g->begin(), g->end());
    } else {
      t.error(key, "unknown point or group " + quoted(n) +
                       " (define it in a [[point]] table, or use a generated node name or a group: "
                       "ring nets define '<net>.top', '<net>.bottom', '<net>.left', '<net>.right', "
                       "'<net>.row:J', and '<group>:rev' reverses one)");
      ok = false;
    }
  }
  if (!ok) return {};
  return out;
}

bool ModelBuilder::claim_name(Table& t, std::string_view key, const std::string& kind, const std::string& name) {
  origin_where_ = t.where(key);
  origin_key_ = t.path();
  if (name.empty()) {
    t.error(key, "expected a non-empty name");
    return false;
  }
  for (unsigned char c : name)
    if (c < 0x20 || c == 0x7f) {
      t.error(key, "expected a name without control characters, got " + quoted(name));
      return false;
    }
  // Node names share one namespace with generated nodes ("cable[3]").
  if (kind == "node" && find_node(name) >= 0) {
    t.error(key, "a node named " + quoted(name) + " already exists");
    return false;
  }
  const auto [it, fresh] = names_.emplace(kind + "/" + name, t.path());
  if (!fresh) t.error(key, kind + " name " + quoted(name) + " is already used by " + it->second);
  return fresh;
}

namespace {

void decide_effects(Model& m, uint32_t switched_off) {
  uint32_t e = 0;
  const bool movers = m.nodes.size() > 0 || m.bodies.size() > 0;
  if (m.gravity.norm() > 0 && movers) e |= kGravity;
  for (const Phase& p : m.phases) {
    if (p.damping > 0) e |= kDamping;
    if (p.stiffness_damping > 0) e |= kStiffnessDamping;
  }
  if (m.bodies.size() > 0) e |= kBodies;
  if (m.bodies.size() > 0 && (m.contact_set.segments() > 0 || !m.contact_set.lone_node.empty())) {
    e |= kContact;
    if (m.contact.friction > 0) e |= kContactFriction;
  }
  if (m.effects & kGround) {
    e |= kGround;
    if (m.ground.law.friction > 0) e |= kContactFriction;
  }
  for (const ComponentKind& k : component_kinds())
    if (k.effects && k.count(m) > 0) e |= k.effects(m);
  m.effects = e & ~switched_off;
}

}  // namespace

Model build_model(const SceneDoc& doc) {
  Diagnostics diag;
  Table root = doc.root(&diag);
  ModelBuilder b;
  b.m.scene_path = doc.file();
  b.m.scene_text = doc.effective_text();
  b.m.scene_file_text = doc.text();
  b.m.scene_changes = doc.changes();

  const scene::SolverOptions opt = scene::read_solver(root, b);
  for (const ComponentKind& k : component_kinds()) k.build(root, b);
  contact::build(root, b);
  scene::read_sensors(root, b);
  scene::read_phases(root, b);
  scene::read_measures(root, b);
  scene::read_sensitivity(root, b);
  const uint32_t off = scene::read_effect_switches(root);
  root.finish();
  for (const auto& [first, again] : b.name_clashes())
    diag.error(b.node_where(again), b.node_key(again),
               "generates node " + quoted(b.m.nodes.name[again]) + ", a name " + b.node_key(first) +
                   " already gave its node: rename one of them");
  diag.throw_if_errors();

  Model& m = b.m;
  // A free node needs mass; an anchor that lets go frees its node.
  std::vector<uint8_t> held(m.nodes.size(), 0);
  for (int a = 0; a < m.anchors.size(); ++a) held[m.anchors.node[a]] = m.anchors.release_force[a] < kInf ? 2 : 1;
  // At most a few messages per kind of problem: one bad table can make thousands of nodes.
  int massless = 0, nonfinite = 0;
  for (int i = 0; i < m.nodes.size(); ++i) {
    if (!std::isfinite(m.nodes.mass[i]) || !m.nodes.x0[i].allFinite()) {
      if (nonfinite++ < 5)
        diag.error(b.node_where(i), b.node_key(i),
                   "node " + quoted(m.nodes.name[i]) +
                       " has a non-finite mass or position: check this table's sizes, positions and densities");
    } else if (!(m.nodes.mass[i] > 0) && held[i] != 1) {
      if (massless++ < 5)
        diag.error(b.node_where(i), b.node_key(i),
                   "node " + quoted(m.nodes.name[i]) +
                       " has no mass: give the point a mass [kg], attach a cable, or anchor it without release");
    }
  }
  if (massless > 5) diag.error(doc.file(), "", std::to_string(massless - 5) + " more nodes have no mass");
  if (nonfinite > 5) diag.error(doc.file(), "", std::to_string(nonfinite - 5) + " more nodes are non-finite");
  diag.throw_if_errors();

  // Contact segments from every kind with geometry; the rest of the nodes are points.
  ContactSet& cs = m.contact_set;
  const std::vector<ComponentKind>& kinds = component_kinds();
  std::vector<int> order;
  for (int k = 0; k < static_cast<int>(kinds.size()); ++k)
    if (kinds[k].segments) order.push_back(k);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return kinds[a].segment_order < kinds[b].segment_order; });
  for (int k : order) {
    cs.kind_index.push_back(k);
    cs.kind_names.push_back(kinds[k].name);
    kinds[k].segments(m, cs);
  }
  std::vector<uint8_t> on_seg(m.nodes.size(), 0);
  for (int e = 0; e < cs.segments(); ++e) on_seg[cs.seg0[e]] = on_seg[cs.seg1[e]] = 1;
  for (int i = 0; i < m.nodes.size(); ++i)
    if (!on_seg[i]) cs.lone_node.push_back(i);

  decide_effects(m, off);
  collect_kernels(m);

  // The phases' step count must be representable and affordable.
  double total_steps = 0;
  for (const Phase& ph : m.phases) total_steps += ph.duration / m.dt;
  if (!(total_steps <= 1e9)) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "the phases need %.3g steps of dt = %.4g s (at most 1e9): raise dt or shorten the phases",
                  total_steps, m.dt);
    diag.error(opt.dt_where, "solver.dt", buf);
    diag.throw_if_errors();
  }

  if (opt.mass_scaling_dt > 0) scale_masses(m, opt.mass_scaling_dt);
  const StableStep st = estimate_stable_step(m);
  m.dt_critical = st.dt_critical;
  if (m.dt > st.dt_critical && !opt.allow_dt_above_critical) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "dt = %.4g s exceeds the estimated critical explicit step %.4g s (set by %s at "
                  "node '%s'); lower dt, or set solver.allow_dt_above_critical = true to run anyway",
                  m.dt, st.dt_critical, st.element.empty() ? "?" : st.element.c_str(),
                  st.node >= 0 ? m.nodes.name[st.node].c_str() : "a boulder");
    diag.error(opt.dt_where, "solver.dt", buf);
    diag.throw_if_errors();
  }
  // Stiffness-proportional damping shortens the critical step of the fastest mode, omega =
  // 2 / dt_critical: dt <= (2 / omega) (sqrt(1 + xi^2) - xi) with xi = beta omega / 2, i.e.
  // beta <= (1 - r^2) / (r omega) with r = omega dt / 2.
  for (const Phase& p : m.phases) {
    if (!(p.stiffness_damping > 0) || opt.allow_dt_above_critical || !std::isfinite(st.dt_critical)) continue;
    const double w = 2 / st.dt_critical, xi = 0.5 * p.stiffness_damping * w;
    const double dt_damped = (2 / w) * (std::sqrt(1 + xi * xi) - xi), r = 0.5 * w * m.dt;
    if (m.dt <= dt_damped) continue;
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "phase '%s': stiffness_damping = %.4g s lowers the critical step to %.4g s, below dt = %.4g s; "
                  "at this dt it may be at most %.4g s",
                  p.name.c_str(), p.stiffness_damping, dt_damped, m.dt, (1 - r * r) / (r * w));
    diag.error(opt.dt_where, "solver.dt", buf);
    diag.throw_if_errors();
  }
  // The estimate holds for the initial lengths: sliding may not shorten a segment past it.
  m.sliding.step_limited = sliding_cable::limit_shortening(m);
  return std::move(b.m);
}

Model load_model(const std::string& path, const std::vector<std::string>& overrides) {
  SceneDoc doc = SceneDoc::load(path);
  for (const std::string& o : overrides) doc.apply_override(o);
  return build_model(doc);
}

}  // namespace nf
