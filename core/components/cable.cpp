#include "components/cable.h"

#include "base/axial_damping.h"
#include "base/format.h"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace nf::cable {

Section read_section(Table& t) {
  Section s;
  s.diameter = t.req_number("diameter", Range::positive());
  const double nominal_area = std::numbers::pi * s.diameter * s.diameter / 4;
  s.area = t.number("area", nominal_area, Range::positive());
  s.youngs = t.number("youngs_modulus", 100e9, Range::positive());
  const double density = t.number("density", 7850, Range::positive());  // [kg/m^3]
  s.linear_density = t.number("linear_density", density * s.area, Range::non_negative());
  s.pretension = t.number("pretension", 0, Range::non_negative());
  return s;
}

double rest_length_for(double geometric_len, double tension, double ea) { return geometric_len / (1 + tension / ea); }

int add_bar(ModelBuilder& b, int n0, int n1, double rest_len, double ea, int cable, double linear_density) {
  Bars& bars = b.m.bars;
  bars.n0.push_back(n0);
  bars.n1.push_back(n1);
  bars.rest_len.push_back(rest_len);
  bars.ea.push_back(ea);
  bars.cable.push_back(cable);
  const double half = 0.5 * linear_density * rest_len;  // [kg]
  b.m.nodes.mass[n0] += half;
  b.m.nodes.mass[n1] += half;
  return bars.size() - 1;
}

void build(Table& root, ModelBuilder& b) {
  for (Table& t : root.tables("cable")) {
    CableInfo c;
    c.name = t.req_string("name");
    b.claim_name(t, "name", "cable", c.name);
    // Route: node names and route groups ("net.top"), expanded in order.
    const std::vector<std::string> pts = t.req_string_list("points", 1);
    const Section s = read_section(t);
    const int per_span = t.integer("segments", 0, 0, 100000);
    const double seg_len = t.number("segment_length", 0, Range::non_negative());
    t.finish();
    if (t.failed()) {  // reported: build nothing from a bad table
      b.failed_table("cable", c.name);
      continue;
    }
    c.diameter = s.diameter;
    c.youngs = s.youngs;
    c.linear_density = s.linear_density;
    c.pretension = s.pretension;

    if (pts.empty()) continue;  // already reported by req_string_list
    const std::vector<int> ends = b.route_ref(t, "points", pts);
    if (ends.empty()) continue;  // unknown names, reported
    if (ends.size() < 2) {
      t.error("points", "expected a route of at least 2 points (groups expanded), got " + std::to_string(ends.size()));
      continue;
    }
    c.route = ends;
    bool ok = true;
    auto name_of = [&](size_t k) { return quoted(b.m.nodes.name[ends[k]]); };

    const int ci = static_cast<int>(b.m.cables.size());
    const double ea = s.youngs * s.area;
    c.first_bar = b.m.bars.size();
    c.nodes.push_back(ends[0]);
    for (size_t k = 0; k + 1 < ends.size(); ++k) {
      const Vec3 a = b.m.nodes.x0[ends[k]], z = b.m.nodes.x0[ends[k + 1]];
      const double len = (z - a).norm();
      if (!(len > 0)) {
        t.error("points", "span " + name_of(k) + " -> " + name_of(k + 1) + " has zero length: the two points coincide");
        ok = false;
        break;
      }
      // Count in double first: len / seg_len may not fit in an int.
      const double nd = per_span > 0 ? per_span : (seg_len > 0 ? std::ceil(len / seg_len - 1e-9) : 1.0);
      const int n = nd > 100000 ? 100001 : std::max(1, static_cast<int>(nd));
      if (n > 100000) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "gives %.0f segments on one span (at most 100000)", nd);
        t.error("segment_length", buf);
        ok = false;
        break;
      }
      int prev = ends[k];
      for (int j = 1; j <= n; ++j) {
        int next = ends[k + 1];
        if (j < n) {
          const Vec3 x = a + (z - a) * (static_cast<double>(j) / n);
          next = b.add_node(c.name + "[" + std::to_string(c.nodes.size()) + "]", x, 0);
        }
        const double l = (b.m.nodes.x0[next] - b.m.nodes.x0[prev]).norm();
        add_bar(b, prev, next, rest_length_for(l, s.pretension, ea), ea, ci, s.linear_density);
        c.nodes.push_back(next);
        prev = next;
      }
    }
    if (!ok) continue;
    c.n_bars = b.m.bars.size() - c.first_bar;
    b.m.cables.push_back(std::move(c));
  }
}

int count(const Model& m) { return m.bars.size(); }

std::string section_text(double diameter, double area, double youngs, double linear_density, double pretension) {
  std::string s = "\u00d8 " + fmt::fixed(diameter * 1e3, 1) + " mm";
  if (area > 0) s += ", A = " + fmt::sig(area * 1e6, 3) + " mm\u00b2";
  s += ", E = " + fmt::pascal(youngs);
  if (linear_density > 0) s += ", " + fmt::sig(linear_density, 3) + " kg/m";
  return s + ", pretension " + (pretension > 0 ? fmt::kN(pretension, 1) : std::string("none"));
}

int peak_count(const Model& m) { return static_cast<int>(m.cables.size()); }
std::string peak_name(const Model& m, int cable) { return m.cables[cable].name; }
void peak_read(const Model& m, const State& s, double* force) {
  for (size_t c = 0; c < m.cables.size(); ++c) {
    const CableInfo& ci = m.cables[c];
    double f = 0;  // [N]
    for (int b = ci.first_bar; b < ci.first_bar + ci.n_bars; ++b) f = std::max(f, s.tension[b]);
    force[c] = f;
  }
}

void describe(const Model& m, std::vector<KitRow>& rows) {
  for (const CableInfo& c : m.cables) {
    if (c.source == "cable_grid" || c.n_bars == 0) continue;  // a grid describes its own
    const double area = m.bars.ea[c.first_bar] / c.youngs;
    std::vector<std::string> pts;
    for (int n : c.route) pts.push_back(m.nodes.name[n]);
    std::string spec = section_text(c.diameter, area, c.youngs, c.linear_density, c.pretension);
    spec += "; route " + fmt::route(pts);
    if (c.n_bars > static_cast<int>(pts.size()) - 1) spec += ", " + std::to_string(c.n_bars) + " elements";
    if (c.source == "sliding_cable")
      spec +=
          "; declared sliding, it slides at no point (curtain " + m.sliding.curtain + ", pinned points): plain bars";
    rows.push_back({c.source == "sliding_cable" ? "Sliding cable" : "Cable", c.name, "1", spec});
  }
}

// Hot loop: one pass over the bars, gather two nodes, scatter the axial force.
void forces(const Model& m, State& s) {
  const Bars& b = m.bars;
  const int n = b.size();
  const int* n0 = b.n0.data();
  const int* n1 = b.n1.data();
  const double* l0 = b.rest_len.data();
  const double* ea = b.ea.data();
  Vec3* x = s.x.data();
  Vec3* f = s.f.data();
  double* tension = s.tension.data();
  for (int e = 0; e < n; ++e) {
    const Vec3 d = x[n1[e]] - x[n0[e]];
    const double len = d.norm();
    const double ext = len - l0[e];
    // Tension only: a slack bar carries nothing.
    if (ext > 0 && len > 0) {
      const double t = ea[e] / l0[e] * ext;
      const Vec3 fe = (t / len) * d;
      f[n0[e]] += fe;
      f[n1[e]] -= fe;
      tension[e] = t;
    } else {
      tension[e] = 0;
    }
  }
}

void energy(const Model& m, const State& s, Ledger& led) {
  const Bars& b = m.bars;
  double e = 0;
  for (int i = 0; i < b.size(); ++i) {
    const double ext = (s.x[b.n1[i]] - s.x[b.n0[i]]).norm() - b.rest_len[i];
    if (ext > 0) e += 0.5 * b.ea[i] / b.rest_len[i] * ext * ext;
  }
  led.elastic += e;
}

// Axial stiffness plus the geometric stiffness of the pre-tension, per bar.
static double bar_k(const Model& m, int e) {
  const double k = m.bars.ea[e] / m.bars.rest_len[e];
  const double t0 = m.cables.empty() ? 0 : m.cables[m.bars.cable[e]].pretension;
  return k + t0 / m.bars.rest_len[e];
}

void stiffness(const Model& m, const std::vector<double>& inv_mass, std::vector<double>& omega2,
               const State* /*as built*/) {
  const Bars& b = m.bars;
  for (int e = 0; e < b.size(); ++e) {
    const double k = bar_k(m, e);
    const double wi = inv_mass[b.n0[e]], wj = inv_mass[b.n1[e]];
    const double cross = std::sqrt(wi * wj);
    omega2[b.n0[e]] += k * (wi + cross);
    omega2[b.n1[e]] += k * (wj + cross);
  }
}

std::string stiffest_at(const Model& m, int node) {
  const Bars& b = m.bars;
  int best = -1;
  for (int e = 0; e < b.size(); ++e)
    if ((b.n0[e] == node || b.n1[e] == node) && (best < 0 || bar_k(m, e) > bar_k(m, best))) best = e;
  if (best < 0) return "";
  const std::string cname = m.cables.empty() ? "?" : m.cables[b.cable[best]].name;
  char buf[256];
  std::snprintf(buf, sizeof buf, "bar %d of cable '%s' (%s - %s, EA/L0 = %.4g N/m)", best, cname.c_str(),
                m.nodes.name[b.n0[best]].c_str(), m.nodes.name[b.n1[best]].c_str(), bar_k(m, best));
  return buf;
}

int sensor_find(const Model& m, Table& t, std::string& target) {
  const std::string name = t.req_string("cable");
  const int seg = t.integer("segment", 0, -1000000, 1000000);  // read either way: a known key
  int ci = -1;
  for (int c = 0; c < static_cast<int>(m.cables.size()); ++c)
    if (m.cables[c].name == name) ci = c;
  if (ci < 0) return -1;  // not a plain cable: a sliding one may be
  const int k = segment_index(t, name, m.cables[ci].n_bars, seg);
  if (k < 0) return k;
  target = "cable '" + name + "', segment " + std::to_string(k);
  return m.cables[ci].first_bar + k;
}

int segment_index(Table& t, const std::string& name, int n, int seg) {
  const int k = seg < 0 ? n + seg : seg;
  if (k >= 0 && k < n) return k;
  t.error("segment", "cable " + nf::quoted(name) + " has segments 0.." + std::to_string(n - 1) +
                         " (negative counts from the end), got " + std::to_string(seg));
  return -2;
}

double sensor_read(const Model& /*m*/, const State& s, int bar) { return s.tension[bar]; }

void segments(const Model& m, ContactSet& cs) {
  for (int e = 0; e < m.bars.size(); ++e) cs.add(m.bars.n0[e], m.bars.n1[e], e);
}

double segment_force(const Model& /*m*/, const State& s, int bar) { return s.tension[bar]; }

void stiffness_damping(const Model& m, State& s, double beta) {
  const Bars& b = m.bars;
  double p = 0;  // [W]
  for (int e = 0; e < b.size(); ++e) {
    if (!(s.tension[e] > 0)) continue;  // slack: no stiffness
    const int i = b.n0[e], j = b.n1[e];
    p += axial_damping(s.x[i], s.x[j], s.v[i], s.v[j], b.ea[e] / b.rest_len[e], beta, s.f[i], s.f[j]);
  }
  s.energy.damping += p * s.dt;
}

}  // namespace nf::cable
