#include "components/point.h"

#include "base/format.h"

namespace nf::point {

void build(Table& root, ModelBuilder& b) {
  for (Table& t : root.tables("point")) {
    const std::string name = t.req_string("name");
    const Vec3 x = t.req_vec3("position");                           // [m]
    const double mass = t.number("mass", 0, Range::non_negative());  // [kg] lumped
    t.finish();
    if (!b.claim_name(t, "name", "node", name)) continue;
    Points& p = b.m.slots.make<Points>();
    p.node.push_back(b.add_node(name, x, mass));
    p.mass.push_back(mass);
  }
}

int count(const Model& m) {
  const Points* p = m.slots.get<Points>();
  return p ? p->size() : 0;
}

void describe(const Model& m, std::vector<KitRow>& rows) {
  const Points* p = m.slots.get<Points>();
  if (!p || p->size() == 0) return;
  double mass = 0;  // [kg]
  for (double x : p->mass) mass += x;
  rows.push_back({"Points", "\u2014", std::to_string(p->size()),
                  "named points (geometry)" + (mass > 0 ? ", lumped mass " + fmt::kg(mass) : std::string())});
}

}  // namespace nf::point
