#include "components/cable_grid.h"

#include "base/format.h"
#include "components/cable.h"

namespace nf::cable_grid {

void build(Table& root, ModelBuilder& b) {
  for (Table& t : root.tables("cable_grid")) {
    const std::string name = t.req_string("name");
    const Vec3 origin = t.req_vec3("origin");  // [m] corner node [0,0]
    const Vec3 eu = t.req_vec3("edge_u");      // [m] corner [0,0] -> [nu,0]
    const Vec3 ev = t.req_vec3("edge_v");      // [m] corner [0,0] -> [0,nv]
    // One limit: 1998 cells a side keep the grid under 4,000,000 nodes whatever the other.
    const int nu = t.req_integer("cells_u", 1, 1998);
    const int nv = t.req_integer("cells_v", 1, 1998);
    const bool anchored = t.boolean("anchor_border", true);
    const cable::Section s = cable::read_section(t);
    t.finish();
    if (t.failed()) {  // reported: build nothing from a bad table
      b.failed_table("cable", name);
      b.failed_table("anchor*", name + "[");  // its border anchors, by their node names
      continue;
    }
    if (!b.claim_name(t, "name", "cable", name)) continue;
    if (!(eu.norm() > 0) || !(ev.norm() > 0) || !(eu.cross(ev).norm() > 1e-12 * eu.norm() * ev.norm())) {
      t.error("edge_u", "edge_u and edge_v must be non-zero and not parallel");
      continue;
    }
    const int ci = static_cast<int>(b.m.cables.size());
    CableInfo c;
    c.name = name;
    c.source = "cable_grid";
    c.diameter = s.diameter;
    c.youngs = s.youngs;
    c.linear_density = s.linear_density;
    c.pretension = s.pretension;
    c.first_bar = b.m.bars.size();
    std::vector<int> id((nu + 1) * (nv + 1));
    for (int j = 0; j <= nv; ++j)
      for (int i = 0; i <= nu; ++i) {
        const Vec3 x = origin + eu * (double(i) / nu) + ev * (double(j) / nv);
        const std::string nn = name + "[" + std::to_string(i) + "," + std::to_string(j) + "]";
        id[j * (nu + 1) + i] = b.add_node(nn, x, 0);
        c.nodes.push_back(id[j * (nu + 1) + i]);
      }
    const double ea = s.youngs * s.area;
    auto bar = [&](int p, int q) {
      const double l = (b.m.nodes.x0[q] - b.m.nodes.x0[p]).norm();
      cable::add_bar(b, p, q, cable::rest_length_for(l, s.pretension, ea), ea, ci, s.linear_density);
    };
    // Bars along u, then along v; a border bar joins two anchors and is kept for contact.
    for (int j = 0; j <= nv; ++j)
      for (int i = 0; i < nu; ++i) bar(id[j * (nu + 1) + i], id[j * (nu + 1) + i + 1]);
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i <= nu; ++i) bar(id[j * (nu + 1) + i], id[(j + 1) * (nu + 1) + i]);
    c.n_bars = b.m.bars.size() - c.first_bar;
    b.m.cables.push_back(std::move(c));
    Grids& g = b.m.slots.make<Grids>();
    g.cable.push_back(ci);
    g.cells_u.push_back(nu);
    g.cells_v.push_back(nv);
    g.len_u.push_back(eu.norm());
    g.len_v.push_back(ev.norm());
    g.anchored.push_back(anchored ? 1 : 0);
    if (anchored)
      for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i)
          if (i == 0 || j == 0 || i == nu || j == nv) {
            const int n = id[j * (nu + 1) + i];
            b.m.anchors.node.push_back(n);
            b.m.anchors.release_force.push_back(kInf);
            b.m.anchors.name.push_back(b.m.nodes.name[n]);
            b.m.anchors.generated.push_back(1);
          }
  }
}

int count(const Model& m) {
  const Grids* g = m.slots.get<Grids>();
  return g ? g->size() : 0;
}

void describe(const Model& m, std::vector<KitRow>& rows) {
  const Grids* g = m.slots.get<Grids>();
  for (int k = 0; g && k < g->size(); ++k) {
    const CableInfo& c = m.cables[g->cable[k]];
    const int nu = g->cells_u[k], nv = g->cells_v[k];
    std::string spec =
        fmt::fixed(g->len_u[k], 2) + " m \u00d7 " + fmt::fixed(g->len_v[k], 2) + " m, " + std::to_string(nu) +
        " \u00d7 " + std::to_string(nv) + " cells (" + fmt::fixed(g->len_u[k] / nu * 1e3, 0) + " mm mesh), " +
        cable::section_text(c.diameter, m.bars.ea[c.first_bar] / c.youngs, c.youngs, c.linear_density, c.pretension);
    if (g->anchored[k]) spec += ", border anchored";
    rows.push_back({"Cable net (grid)", c.name, std::to_string(c.n_bars) + " bars", spec});
    if (g->anchored[k])
      rows.push_back({"Anchors (grid border)", c.name, std::to_string(2 * (nu + nv)) + " border nodes",
                      "every border node of the grid is fixed"});
  }
}

}  // namespace nf::cable_grid
