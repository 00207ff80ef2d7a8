#include "components/anchor.h"

#include "base/format.h"

namespace nf::anchor {

void build(Table& root, ModelBuilder& b) {
  for (Table& t : root.tables("anchor")) {
    const std::string pt = t.req_string("point");
    const std::string name = t.string("name", pt);
    const double release = t.number("release_force", kInf, {0, kInf, true, false, true});  // [N]
    t.finish();
    const int n = b.node_ref(t, "point", pt);
    if (n < 0 || !b.claim_name(t, "name", "anchor", name)) continue;
    bool held = false;
    for (int a = 0; a < b.m.anchors.size() && !held; ++a)
      if (b.m.anchors.node[a] == n) {
        t.error("point", "point " + quoted(pt) + " is already held by anchor " + quoted(b.m.anchors.name[a]));
        held = true;
      }
    if (held) continue;
    b.m.anchors.node.push_back(n);
    b.m.anchors.release_force.push_back(release);
    b.m.anchors.name.push_back(name);
    b.m.anchors.generated.push_back(0);
  }
}

int peak_count(const Model& m) { return m.anchors.size(); }
std::string peak_name(const Model& m, int anchor) { return m.anchors.name[anchor]; }
void peak_read(const Model& m, const State& s, double* force) {
  for (int a = 0; a < m.anchors.size(); ++a) force[a] = s.reaction[a].norm();
}

void describe(const Model& m, std::vector<KitRow>& rows) {
  const Anchors& a = m.anchors;
  std::vector<std::string> names, rel;
  for (int k = 0; k < a.size(); ++k) {
    if (k < static_cast<int>(a.generated.size()) && a.generated[k]) continue;  // described by its kind
    names.push_back(a.name[k]);
    if (a.release_force[k] < kInf) rel.push_back(a.name[k] + " " + fmt::force(a.release_force[k]));
  }
  if (names.empty()) return;
  std::string spec = "fixed points: " + fmt::names(names, 8);
  spec += rel.empty() ? "; none releases (release force \u221e)" : "; release forces: " + fmt::names(rel, 6);
  rows.push_back({"Anchors", "\u2014", std::to_string(names.size()), spec});
}

int count(const Model& m) { return m.anchors.size(); }

uint32_t effects(const Model& m) {
  for (double r : m.anchors.release_force)
    if (r < kInf) return kAnchorRelease;
  return 0;
}

void stage(const Model& m, State& s) {
  const Anchors& a = m.anchors;
  const bool release = m.has(kAnchorRelease);
  for (int k = 0; k < a.size(); ++k) {
    if (s.released[k]) continue;
    const int n = a.node[k];
    s.reaction[k] = -s.f[n];
    // The node is held: it feels no net force while the anchor holds.
    s.f[n].setZero();
    if (release && s.reaction[k].norm() > a.release_force[k]) {
      s.released[k] = 1;
      s.inv_mass[n] = 1.0 / m.nodes.mass[n];
      s.f[n] = -s.reaction[k];
      s.reaction[k].setZero();
    }
  }
}

int sensor_find(const Model& m, Table& t, std::string& target) {
  const std::string name = t.req_string("anchor");
  target = "anchor '" + name + "'";
  for (int a = 0; a < m.anchors.size(); ++a)
    if (m.anchors.name[a] == name) return a;
  return -1;
}

double sensor_read(const Model& /*m*/, const State& s, int anchor) { return s.reaction[anchor].norm(); }

}  // namespace nf::anchor
