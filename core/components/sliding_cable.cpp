// Design note. Unknowns per step: sigma_k, the unstretched material moved through point k
// from segment k-1 into segment k, so l_{k-1} -= sigma_k, l_k += sigma_k and the cable's
// total unstretched length is conserved to round-off. Tension T = EA (L - l) / l (tension
// only). At a slipping point the capstan law holds with equality, T_high = e^{mu theta}
// T_low, theta being the angle between the two segments' directions; a sticking point
// keeps sigma_k = 0 while T_high <= e^{mu theta} T_low. Sticking points split the cable
// into runs of slipping points whose material is fixed; along a run every tension is a
// known multiple of the first, so each run is one scalar equation (material conserved) in
// one tension, solved by Newton (solve_run below). The active set starts from the previous
// step's slipping points and is corrected until the slip directions agree with the flows
// and no sticking point violates the law. A segment may not shorten below rest_min (a node
// reaching the next point): the run passes through it at that length. The cable's material
// is massless; its weight is lumped on the route's nodes. The forces are the gradient of
// the elastic energy at the redistributed lengths, so frictionless sliding is
// conservative. A redistribution that would raise the elastic energy at fixed positions
// is scaled back towards sticking (the energy safeguard in solve()).
#include "components/sliding_cable.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>

#include "base/axial_damping.h"
#include "base/format.h"
#include "components/cable.h"
#include "model/stable_dt.h"

namespace nf::sliding_cable {

namespace {

// Anti-cycling: a point whose slip direction was found wrong this many times in one solve
// stays stuck for the rest of it. 2 biased the device elongations at small steps (dt/10
// stuck too often: UL2 0.20 m against 0.37 m); 4 agrees across steps at the same cost.
constexpr int kMaxFlips = 4;
// Upper bound of the polish's symmetric Gauss-Seidel sweeps (a solve the active set left
// off the law; most converge in a few).
constexpr int kPolishSweeps = 20;
// Newton iterations allowed per run solve (a warm start needs 1-3).
constexpr int kNewtonMax = 60;

double seg_energy(double ea, double len, double l) {
  if (len <= l) return 0;
  const double e = len - l;
  return 0.5 * ea * e * e / l;
}

}  // namespace

namespace {

// Divides every span of route longer than seg_len [m] into equal segments by free points,
// so the span can wrap a block and sag; its segments share its material evenly (the solve
// treats the span as one unit, gather_units). Extends mu_pt (0 at a free point, unused)
// and marks the free points in free_pt (both per route point). False (reported) when a
// span would need more than 100000 segments.
bool divide_spans(ModelBuilder& b, Table& t, const std::string& name, double seg_len, std::vector<int>& route,
                  std::vector<double>& mu_pt, std::vector<uint8_t>& free_pt) {
  std::vector<int> out{route[0]};
  std::vector<double> mu{mu_pt[0]};
  std::vector<uint8_t> fp{0};
  for (size_t k = 0; k + 1 < route.size(); ++k) {
    const Vec3 a = b.m.nodes.x0[route[k]], z = b.m.nodes.x0[route[k + 1]];
    const double nd = std::ceil((z - a).norm() / seg_len - 1e-9);  // in double: may not fit an int
    if (nd > 100000) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "gives %.0f segments on one span (at most 100000)", nd);
      t.error("segment_length", buf);
      return false;
    }
    const int n = std::max(1, static_cast<int>(nd));
    for (int j = 1; j < n; ++j) {
      const Vec3 x = a + (z - a) * (static_cast<double>(j) / n);
      out.push_back(b.add_node(name + "[" + std::to_string(out.size()) + "]", x, 0));
      mu.push_back(0.0);
      fp.push_back(1);
    }
    out.push_back(route[k + 1]);
    mu.push_back(mu_pt[k + 1]);
    fp.push_back(0);
  }
  route = std::move(out);
  mu_pt = std::move(mu);
  free_pt = std::move(fp);
  return true;
}

}  // namespace

void build(Table& root, ModelBuilder& b) {
  const std::string cur = root.choice("curtain", "CEF", {"CEF", "CENF", "NCE", "NSL"});
  const Curtain curtain = cur == "CENF"  ? Curtain::kCENF
                          : cur == "NCE" ? Curtain::kNCE
                          : cur == "NSL" ? Curtain::kNSL
                                         : Curtain::kCEF;
  SlidingCables& sc = b.m.sliding;
  sc.curtain = cur;
  for (Table& t : root.tables("sliding_cable")) {
    const std::string name = t.req_string("name");
    // Route: node names and route groups ("net.top"), expanded in order.
    const std::vector<std::string> pts = t.req_string_list("points", 1);
    const cable::Section sec = cable::read_section(t);
    const double mu = t.number("friction", 0.3, Range::non_negative());  // [-] capstan
    // [-] at the points on posts (heads, bases, attachments), which may be saddles or
    // rollers rather than the rings the curtain friction is measured on
    const double mu_post = t.number("post_friction", mu, Range::non_negative());
    std::vector<std::string> pinned;
    if (t.has("pinned")) pinned = t.req_string_list("pinned", 0);
    const double min_ratio = t.number("min_segment_ratio", 0.05, Range::open_closed(0, 1));  // [-]
    // [m] 0: one segment per span; else a longer span is divided into segments sharing its material
    const double seg_len = t.number("segment_length", 0, Range::non_negative());
    t.finish();
    if (t.failed()) {  // reported: build nothing from a bad table
      b.failed_table("cable", name);
      continue;
    }
    if (!b.claim_name(t, "name", "cable", name)) continue;

    if (pts.empty()) continue;  // already reported by req_string_list
    std::vector<int> route = b.route_ref(t, "points", pts);
    bool ok = !route.empty();  // unknown names are reported
    if (ok && route.size() < 2) {
      t.error("points", "expected a route of at least 2 points (groups expanded), got " + std::to_string(route.size()));
      ok = false;
    }
    // Pinned points (names or groups) by node index.
    std::vector<int> pinned_nodes;
    if (!pinned.empty()) {
      pinned_nodes = b.route_ref(t, "pinned", pinned);
      ok = ok && !pinned_nodes.empty();
    }
    if (!ok) continue;
    for (size_t k = 0; k + 1 < route.size(); ++k)
      if (!((b.m.nodes.x0[route[k + 1]] - b.m.nodes.x0[route[k]]).norm() > 0)) {
        t.error("points", "span " + nf::quoted(b.m.nodes.name[route[k]]) + " -> " +
                              nf::quoted(b.m.nodes.name[route[k + 1]]) + " has zero length: the two points coincide");
        ok = false;
      }
    if (!ok) continue;

    // Friction at each interior point from the curtain switch; ends are attached.
    std::vector<double> mu_pt(route.size(), -1);
    bool any_slides = false;
    for (size_t k = 1; k + 1 < route.size(); ++k) {
      if (std::find(pinned_nodes.begin(), pinned_nodes.end(), route[k]) != pinned_nodes.end()) continue;
      const bool net = b.m.nodes.kind[route[k]] == NodeKind::kNet;
      bool slides = false;
      switch (curtain) {
        case Curtain::kCEF:
        case Curtain::kCENF:
          slides = true;
          break;
        case Curtain::kNCE:
          slides = !net;
          break;
        case Curtain::kNSL:
          slides = false;
          break;
      }
      if (!slides) continue;
      mu_pt[k] = curtain == Curtain::kCENF ? 0.0 : b.m.nodes.kind[route[k]] == NodeKind::kPost ? mu_post : mu;
      any_slides = true;
    }

    std::vector<uint8_t> free_pt;
    if (seg_len > 0 && !divide_spans(b, t, name, seg_len, route, mu_pt, free_pt)) continue;

    const double ea = sec.youngs * sec.area;
    if (!any_slides) {
      // Nothing slides: the cable is a chain of ordinary bars (the cheaper kernel).
      CableInfo c;
      c.name = name;
      c.diameter = sec.diameter;
      c.youngs = sec.youngs;
      c.linear_density = sec.linear_density;
      c.pretension = sec.pretension;
      c.first_bar = b.m.bars.size();
      c.nodes = route;
      c.route = route;
      c.source = "sliding_cable";
      const int ci = static_cast<int>(b.m.cables.size());
      for (size_t k = 0; k + 1 < route.size(); ++k) {
        const double l = (b.m.nodes.x0[route[k + 1]] - b.m.nodes.x0[route[k]]).norm();
        cable::add_bar(b, route[k], route[k + 1], cable::rest_length_for(l, sec.pretension, ea), ea, ci,
                       sec.linear_density);
      }
      c.n_bars = b.m.bars.size() - c.first_bar;
      b.m.cables.push_back(std::move(c));
      continue;
    }
    const int ci = sc.size();
    sc.name.push_back(name);
    sc.first.push_back(sc.segments());
    sc.count.push_back(static_cast<int>(route.size()) - 1);
    sc.ea.push_back(ea);
    sc.diameter.push_back(sec.diameter);
    sc.youngs.push_back(sec.youngs);
    sc.linear_density.push_back(sec.linear_density);
    sc.pretension.push_back(sec.pretension);
    for (size_t k = 0; k + 1 < route.size(); ++k) {
      const double l = (b.m.nodes.x0[route[k + 1]] - b.m.nodes.x0[route[k]]).norm();
      const double rest = cable::rest_length_for(l, sec.pretension, ea);
      sc.n0.push_back(route[k]);
      sc.n1.push_back(route[k + 1]);
      sc.rest0.push_back(rest);
      sc.rest_min.push_back(min_ratio * rest);
      sc.mu.push_back(k == 0 ? -1.0 : mu_pt[k]);
      sc.free_point.push_back(free_pt.empty() ? 0 : free_pt[k]);
      sc.on_post.push_back(b.m.nodes.kind[route[k]] == NodeKind::kPost ||
                           b.m.nodes.kind[route[k + 1]] == NodeKind::kPost);
      sc.cable.push_back(ci);
      const double half = 0.5 * sec.linear_density * rest;  // [kg]
      b.m.nodes.mass[route[k]] += half;
      b.m.nodes.mass[route[k + 1]] += half;
    }
    // The solve's units: a span divided by free points is one (see gather_units).
    const int f = sc.first[ci], nk = sc.count[ci];
    int units = 0;
    sc.unit_first.resize(f + nk, 0);
    sc.unit_count.resize(f + nk, 0);
    for (int k = f; k < f + nk; ++k) {
      if (k == f || !sc.free_point[k]) sc.unit_first[f + units++] = k;
      ++sc.unit_count[f + units - 1];
    }
    sc.units.push_back(units);
  }
}

int count(const Model& m) { return m.sliding.segments(); }

int peak_count(const Model& m) { return m.sliding.size(); }
std::string peak_name(const Model& m, int cable) { return m.sliding.name[cable]; }
void peak_read(const Model& m, const State& s, double* force) {
  const SlidingCables& sc = m.sliding;
  for (int c = 0; c < sc.size(); ++c) {
    double f = 0;  // [N]
    for (int k = sc.first[c]; k < sc.first[c] + sc.count[c]; ++k) f = std::max(f, s.slide.tension[k]);
    force[c] = f;
  }
}

void describe(const Model& m, std::vector<KitRow>& rows) {
  const SlidingCables& sc = m.sliding;
  const bool declared = sc.size() > 0 || std::any_of(m.cables.begin(), m.cables.end(),
                                                     [](const CableInfo& c) { return c.source == "sliding_cable"; });
  if (!declared) return;
  rows.push_back({"Curtain connection", sc.curtain, "\u2014",
                  "how the cables slide through the net and the post heads (scene key 'curtain')"});
  for (int c = 0; c < sc.size(); ++c) {
    const int k0 = sc.first[c], nk = sc.count[c];
    std::vector<std::string> pts{m.nodes.name[sc.n0[k0]]};
    std::vector<std::string> pinned;
    std::vector<double> mus;  // the distinct friction coefficients where it slides
    int free = 0;             // free points dividing its spans (not route points)
    for (int k = k0; k < k0 + nk; ++k) {
      if (k + 1 < k0 + nk && sc.free_point[k + 1]) {  // segment k ends on a free point
        ++free;
        continue;
      }
      pts.push_back(m.nodes.name[sc.n1[k]]);
    }
    for (int k = k0 + 1; k < k0 + nk; ++k) {  // point k0 is the cable's attached end
      if (sc.free_point[k]) continue;
      if (sc.mu[k] < 0)
        pinned.push_back(m.nodes.name[sc.n0[k]]);
      else if (std::find(mus.begin(), mus.end(), sc.mu[k]) == mus.end())
        mus.push_back(sc.mu[k]);
    }
    std::sort(mus.begin(), mus.end());
    std::string mu;
    for (double x : mus) mu += (mu.empty() ? "" : ", ") + fmt::fixed(x, 2);
    std::string spec = cable::section_text(sc.diameter[c], sc.ea[c] / sc.youngs[c], sc.youngs[c], sc.linear_density[c],
                                           sc.pretension[c]);
    spec += ", capstan friction \u03bc = " + (mu.empty() ? std::string("\u2014") : mu);
    const int interior = nk - 1 - free;
    spec += "; route " + fmt::route(pts) + "; slides at " + std::to_string(interior - static_cast<int>(pinned.size())) +
            " of its " + std::to_string(interior) + " interior points";
    if (!pinned.empty()) spec += ", pinned at " + fmt::names(pinned, 4);
    if (free > 0) spec += "; spans divided by " + std::to_string(free) + " points sharing each span's material evenly";
    rows.push_back({"Sliding cable", sc.name[c], "1", spec});
  }
}

uint32_t effects(const Model& m) {
  uint32_t e = 0;
  for (int k = 0; k < m.sliding.segments(); ++k)
    if (m.sliding.mu[k] >= 0) {
      e |= kSliding;
      if (m.sliding.mu[k] > 0) e |= kSlidingFriction;
    }
  return e;
}

void init_state(const Model& m, State& s) {
  const int n = m.sliding.segments();
  SlidingCableState& st = s.slide;
  st.rest = m.sliding.rest0;
  st.tension.assign(n, 0.0);
  st.slip.assign(n, 0);
  st.slipped.assign(n, 0.0);
  for (auto* v : {&st.len, &st.ex, &st.sigma, &st.coef, &st.lnew, &st.work, &st.t_start, &st.unit_tension, &st.ulen,
                  &st.urest, &st.urest_min, &st.umu, &st.rest_old})
    v->assign(n, 0.0);
  st.dir.assign(n, Vec3::Zero());
  st.udin.assign(n, Vec3::Zero());
  st.udout.assign(n, Vec3::Zero());
  st.uslip.assign(n, 0);
  st.flips.assign(n, 0);
  st.group.assign(n, 0);
  st.group_end.assign(n, 0);
  // The first step's start: the built lengths at the initial positions.
  const SlidingCables& sc = m.sliding;
  st.f_start.assign(n, Vec3::Zero());
  st.e_start.assign(n, 0.0);
  for (int k = 0; k < n; ++k) {
    const Vec3 d = s.x[sc.n1[k]] - s.x[sc.n0[k]];
    const double L = d.norm(), l = st.rest[k], ea = sc.ea[sc.cable[k]];
    if (!(L > l)) continue;
    st.f_start[k] = (ea * (L - l) / (l * L)) * d;
    st.e_start[k] = seg_energy(ea, L, l);
  }
}

namespace {

// A divided cable's spans as the solve's units (slot first + u). The points dividing a span
// are carried by its material, which is re-shared evenly along the span as material enters
// or leaves at its ends: every segment of the span keeps the same unstretched length
// l = S / n, so the span is one unknown S. Its elastic energy's derivative in S is then that
// of one segment of length n R (R the rms of the segments' lengths, each taken at least l:
// a slack segment stores nothing), so the solve treats the span as that segment, exactly
// while the span is taut and to first order in a step where part of it goes slack. An even
// share is what keeps the points apart: frictionless points that the material slid through
// would be beads, pulled by their weight to the low point of a sagging span.
void gather_units(const SlidingCables& sc, SlidingCableState& st, int c) {
  for (int u = sc.first[c]; u < sc.first[c] + sc.units[c]; ++u) {
    const int a = sc.unit_first[u], cnt = sc.unit_count[u];
    double S = 0, lmin = 0;  // [m]
    for (int j = a; j < a + cnt; ++j) S += st.rest[j], lmin = std::max(lmin, sc.rest_min[j]);
    double L = st.len[a];  // [m]
    if (cnt > 1) {
      const double l = S / cnt;
      double sq = 0;  // [m^2]
      for (int j = a; j < a + cnt; ++j) sq += std::max(st.len[j], l) * std::max(st.len[j], l);
      L = std::sqrt(cnt * sq);
    }
    st.ulen[u] = L;
    st.urest[u] = S;
    st.urest_min[u] = cnt * lmin;
    st.umu[u] = sc.mu[a];
    st.uslip[u] = st.slip[a];
    st.udin[u] = st.dir[a];
    st.udout[u] = st.dir[a + cnt - 1];
  }
}

// Friction work of a cable's step. The cable's own balance over the step: the work the
// nodes did on it, with the integrator's trapezoid 1/2 (F0 + F1) . dx (velocity Verlet's
// kinetic energy change), minus the change of its elastic energy from (x0, l0) to (x1, l1)
// (e1 [J] at the end), dx = dt v (the drift's half-step velocity). The start F0 and its
// energy are the last commit's (f_start, e_start). Where a post's rotation moved a node
// (not dt v) the start is rebuilt at x0 = x1 - dt v, l0 the lengths before this
// redistribution: the work and the energy change then follow the same path, and the gap
// between that path and the arc cancels to first order. Booking this (rather than sigma
// times the jump of -dE/dl at the committed tensions, whose error is O(k dx^2 (e - 1)) per
// step, an energy gain of a few % where a cable slides fast through light net nodes) makes
// the ledger close to the integrator's order (a step's value can come out negative: the
// scheme's own error, booked where it arises). Segments a..b-1, l0 and t1 [N] per segment.
double friction_work(const SlidingCables& sc, const State& s, int a, int b, double ea, const double* l0,
                     const double* t1, double e1) {
  const SlidingCableState& st = s.slide;
  const double dt = s.dt;
  double e0 = 0, work = 0;
  for (int k = a; k < b; ++k) {
    const int i = sc.n0[k], j = sc.n1[k];
    const Vec3 dv = dt * (s.v[j] - s.v[i]);
    Vec3 f0 = st.f_start[k];  // [N] on n0
    if (sc.on_post[k]) {
      const Vec3 d0 = (s.x[j] - s.x[i]) - dv;
      const double L0 = d0.norm();
      const double t0_L0 = L0 > l0[k] ? ea * (L0 - l0[k]) / (l0[k] * L0) : 0.0;  // [N/m] tension / length
      e0 += 0.5 * t0_L0 * L0 * (L0 - l0[k]);
      f0 = t0_L0 * d0;
    } else {
      e0 += st.e_start[k];
    }
    // Forces on i (n0): t dir, on j: -t dir; the nodes do work on the cable against them.
    work += 0.5 * (f0 + t1[k] * st.dir[k]).dot(dv);
  }
  return work - (e1 - e0);
}

// The next step's start of segment k for the friction work: its force on n0 [N] and its
// elastic energy [J] at tension T [N], length L and material l [m] as committed.
inline void keep_start(SlidingCableState& st, int k, double T, double L, double l) {
  st.f_start[k] = T * st.dir[k];
  st.e_start[k] = 0.5 * T * (L - l);
}

// A divided cable's commit: each span's new material l1 [m] shared evenly among its
// segments (where material moved), every segment's tension from its own length, the slip
// state and the units' tensions t1 [N] (the next warm start) kept. Returns the friction work.
double commit_units(const SlidingCables& sc, State& s, int c, bool moved, const double* sig, const int8_t* slip,
                    const double* l1, const double* t1) {
  SlidingCableState& st = s.slide;
  const double ea = sc.ea[c];
  double* l_old = st.rest_old.data();
  double e1 = 0;  // [J]
  for (int u = sc.first[c]; u < sc.first[c] + sc.units[c]; ++u) {
    const int a = sc.unit_first[u], cnt = sc.unit_count[u];
    if (sig[u] != 0) st.slipped[a] += std::abs(sig[u]);
    st.slip[a] = slip[u];
    st.unit_tension[u] = t1[u];
    const double l = l1[u] / cnt;  // [m]
    for (int k = a; k < a + cnt; ++k) {
      l_old[k] = st.rest[k];
      if (moved) st.rest[k] = l;
      const double T = st.len[k] > st.rest[k] ? ea * (st.len[k] - st.rest[k]) / st.rest[k] : 0.0;
      st.tension[k] = T;
      e1 += 0.5 * T * (st.len[k] - st.rest[k]);
      s.f[sc.n0[k]] += T * st.dir[k];
      s.f[sc.n1[k]] -= T * st.dir[k];
    }
  }
  const int f = sc.first[c], e = f + sc.count[c];
  const double released = moved ? friction_work(sc, s, f, e, ea, l_old, st.tension.data(), e1) : 0.0;
  for (int k = f; k < e; ++k) keep_start(st, k, st.tension[k], st.len[k], st.rest[k]);  // after friction_work
  return released;
}

// The solve of cable c, compiled apart for divided cables (kDivided) and the others.
template <bool kDivided>
double solve_cable(const Model& m, State& s, int c) {
  const SlidingCables& sc = m.sliding;
  SlidingCableState& st = s.slide;
  const int f = sc.first[c], n_seg = sc.count[c];
  // The solve's units: the segments, or on a divided cable its spans (see gather_units).
  constexpr bool divided = kDivided;
  const int n = sc.units[c], e = f + n;
  const double ea = sc.ea[c];
  const bool friction = m.has(kSlidingFriction);
  double* sig = st.sigma.data();
  double* ex = st.ex.data();

  // Geometry of every segment.
  for (int k = f; k < f + n_seg; ++k) {
    const Vec3 d = s.x[sc.n1[k]] - s.x[sc.n0[k]];
    st.len[k] = d.norm();
    st.dir[k] = st.len[k] > 0 ? Vec3(d / st.len[k]) : Vec3(Vec3::Zero());
  }
  if (divided) gather_units(sc, st, c);
  // Per unit, slot f + u: length [m], material [m], its minimum [m], friction at its first
  // point [-], slip state there, tension (the warm start) [N], directions at both ends.
  const double* len = divided ? st.ulen.data() : st.len.data();
  double* rest = divided ? st.urest.data() : st.rest.data();
  const double* rest_min = divided ? st.urest_min.data() : sc.rest_min.data();
  const double* mu_at = divided ? st.umu.data() : sc.mu.data();
  int8_t* slip = divided ? st.uslip.data() : st.slip.data();
  const double* tens = divided ? st.unit_tension.data() : st.tension.data();
  const Vec3* din = divided ? st.udin.data() : st.dir.data();
  const Vec3* dout = divided ? st.udout.data() : st.dir.data();

  // The capstan factor e^{mu theta} at every point.
  sig[f] = 0;  // no point before the first segment (rest_of reads it); solve_runs sets the rest
  for (int k = f + 1; k < e; ++k) {
    const double mu = mu_at[k];
    if (mu < 0) continue;
    const double cth = std::clamp(dout[k - 1].dot(din[k]), -1.0, 1.0);
    ex[k] = friction && mu > 0 ? std::exp(mu * std::acos(cth)) : 1.0;
  }
  // Pinched groups. A segment at its minimum length is a node pressed against the next
  // point (a ring at a post head): the cable runs through both as through one contact, so
  // the points p..q around such segments slip together, material passing through at the
  // minimum length, and their wrap is the cable's turn between the segments outside the
  // group, shared out between them. The short segment's own direction (where the node sits
  // on the other's circumference) is no direction of the cable: it made the two points
  // zig-zag, up to 3.9 rad of wrap where the cable turned 1.0, and draining it from both
  // sides held the cable (a ring at P2's head stopped the feed from module 1).
  int* ghead = st.group.data();
  int* gend = st.group_end.data();
  for (int p = f + 1; p < e; ++p) {
    int q = p;
    while (q + 1 < e && mu_at[q] >= 0 && mu_at[q + 1] >= 0 && rest[q] <= rest_min[q] * (1 + 1e-9)) ++q;
    for (int j = p; j <= q; ++j) ghead[j] = p, gend[j] = q;
    if (q == p) continue;
    const double th = std::acos(std::clamp(dout[p - 1].dot(din[q]), -1.0, 1.0));  // [rad]
    for (int j = p; j <= q; ++j) ex[j] = friction && mu_at[j] > 0 ? std::exp(mu_at[j] * th / (q - p + 1)) : 1.0;
    p = q;
  }
  if (n < 2) {  // no interior point: a single bar, or a chain of them
    for (int k = f; k < f + n_seg; ++k) {
      const double l = st.rest[k];
      const double T = st.len[k] > l ? ea * (st.len[k] - l) / l : 0.0;
      st.tension[k] = T;
      keep_start(st, k, T, st.len[k], l);
      s.f[sc.n0[k]] += st.f_start[k];
      s.f[sc.n1[k]] -= st.f_start[k];
    }
    return 0;
  }
  auto rest_of = [&](int k) { return rest[k] + sig[k] - (k + 1 < e ? sig[k + 1] : 0.0); };
  auto tension = [&](int k, double l) { return len[k] > l ? ea * (len[k] - l) / l : 0.0; };
  auto free_pt = [&](int k) { return slip[k] == 1 || slip[k] == -1; };

  // Tensions at the step's start lengths [N] (kept: the energy safeguard's reference).
  double* t_start = st.t_start.data();
  double tmax = 0;
  for (int k = f; k < e; ++k) {
    t_start[k] = tension(k, rest[k]);
    tmax = std::max(tmax, t_start[k]);
  }
  // [N] relative to the peak tension, floored at the round-off of EA (L - l) / l.
  const double tol = sc.tolerance * tmax + 100 * std::numeric_limits<double>::epsilon() * ea;

  // One run: segments a..b around the slipping points a+1..b, between sticking points (or
  // the cable's ends), so the run's material S is fixed. Along it the capstan equalities
  // give every tension from the first's, T_j = c_j T (c_j the product of the points'
  // factors e^(+-mu theta)), and each length from its tension, l_j = EA L_j / (EA + T_j),
  // never below rest_min (a segment at its minimum is passed through: its two points act
  // as one). The one unknown T solves g(T) = sum_j l_j(T) - S = 0; g is convex and
  // decreasing, so Newton converges monotonically once left of the root (one step from a
  // warm start on the right lands there). No slipping run is coupled to another: no
  // linear system, no serial chain of divisions.
  double* coef = st.coef.data();  // c_j [-]
  double* lnew = st.lnew.data();  // l_j [m]
  auto solve_run = [&](int a, int b) {
    double S = 0, g0 = 0, c = 1;
    for (int j = a; j <= b; ++j) {
      if (j > a) c = slip[j] == 1 ? c * ex[j] : c / ex[j];
      coef[j] = c;
      S += rest[j];
      g0 += std::max(rest_min[j], len[j]);
    }
    g0 -= S;
    int its = 0;
    if (g0 <= 0) {
      // Slack at zero tension: every segment at least its length; the excess stays where it
      // was (the least material moved).
      double room = 0;
      for (int j = a; j <= b; ++j) room += std::max(0.0, rest[j] - std::max(rest_min[j], len[j]));
      const double share = room > 0 ? -g0 / room : 0.0;
      for (int j = a; j <= b; ++j) {
        const double mj = std::max(rest_min[j], len[j]);
        lnew[j] = mj + share * std::max(0.0, rest[j] - mj);
      }
    } else {
      double T = std::max(0.0, tens[a]);  // warm start: last step's tension [N]
      const double g_floor = 4.0 * (b - a + 3) * std::numeric_limits<double>::epsilon() * S;  // [m]
      for (; its < kNewtonMax; ++its) {
        double g = -S, dg = 0;
        for (int j = a; j <= b; ++j) {
          const double inv_q = 1 / (ea + coef[j] * T);  // the iteration's one division
          const double l = ea * len[j] * inv_q;
          const bool above = l > rest_min[j];
          lnew[j] = above ? l : rest_min[j];
          g += lnew[j];
          dg -= above ? l * coef[j] * inv_q : 0.0;  // dl_j/dT
        }
        // The remainder lands on the last segment: its tension error is its stiffness
        // times g.
        const double kb = lnew[b] > 0 ? ea * len[b] / (lnew[b] * lnew[b]) : 0.0;
        if (std::abs(g) * kb <= tol || !(dg < 0)) break;
        // g's own round-off (a sum of b - a + 1 lengths, each a few ulps off) is as close
        // as it gets: on a slack run the last segment's stiffness magnifies it above tol.
        if (std::abs(g) <= g_floor) break;
        double Tn = T - g / dg;
        if (!(Tn > 0)) Tn = 0;
        if (std::abs(Tn - T) <= 1e-15 * T) break;  // stagnated at round-off
        T = Tn;
      }
      if (its == kNewtonMax) ++st.newton_capped;
    }
    double cum = 0;  // material moved through point j+1 [m]
    for (int j = a; j < b; ++j) {
      cum += rest[j] - lnew[j];
      sig[j + 1] = cum;
    }
    return its;
  };
  auto solve_runs = [&] {
    int its = 0;
    for (int k = f + 1; k < e;) {
      if (!free_pt(k)) {
        sig[k++] = 0;
        continue;
      }
      int k1 = k;
      while (k1 + 1 < e && free_pt(k1 + 1)) ++k1;
      its += solve_run(k - 1, k1);
      k = k1 + 1;
    }
    return its;
  };

  // Active set, warm-started from the previous step's slipping points: solve the runs, let
  // the points whose flow disagrees with their slip direction stick, then let the sticking
  // points that violate the law slip, until nothing changes.
  for (int k = f + 1; k < e; ++k) {
    if (mu_at[k] < 0) slip[k] = 0;
    st.flips[k] = 0;
  }
  auto group_factor = [&](int k) {  // the capstan factor across group k (its head)
    double E = 1;
    for (int j = k; j <= gend[k]; ++j) E *= ex[j];
    return E;
  };
  for (int p = f + 1; p < e; p = gend[p] + 1) {  // a group slips as one (warm start)
    bool same = true;
    for (int j = p + 1; j <= gend[p]; ++j) same = same && slip[j] == slip[p];
    if (!same)
      for (int j = p; j <= gend[p]; ++j) slip[j] = 0;
  }
  int iters = 0;
  bool settled = false;
  for (int pass = 0; pass < 32 && !settled; ++pass) {
    iters += solve_runs();
    // In each run only the point whose flow is the most wrong sticks: sticking them all at
    // once overcorrects (their neighbours' flows change with them) and the active set
    // cycles (barrier A: 29,000 of 580,000 solves cycled and left the law off by up to 60 %
    // of the peak tension for the polish; 21 now).
    bool changed = false;
    int worst = -1;
    double wrong = 0;  // [m]
    for (int k = f + 1; k <= e; ++k) {
      const bool in_run = k < e && free_pt(k);
      if (in_run && slip[k] * sig[k] < -wrong) wrong = -slip[k] * sig[k], worst = k;
      if (!in_run && worst >= 0) {
        for (int j = ghead[worst]; j <= gend[worst]; ++j) slip[j] = 0, ++st.flips[j];
        changed = true;
        worst = -1, wrong = 0;
      }
    }
    if (changed) continue;
    for (int k = f; k < e; ++k) st.work[k] = tension(k, rest_of(k));
    const double* T = st.work.data();
    for (int k = f + 1; k < e; k = gend[k] + 1) {  // k heads its group
      if (mu_at[k] < 0 || slip[k] != 0 || st.flips[k] >= kMaxFlips) continue;
      const int q = gend[k];
      const double E = group_factor(k);
      const int8_t dir = T[q] > E * T[k - 1] + tol ? 1 : (T[k - 1] > E * T[q] + tol ? -1 : 0);
      for (int j = k; dir != 0 && j <= q; ++j) slip[j] = dir;
      changed = changed || dir != 0;
    }
    settled = !changed;
  }
  if (!settled) iters += solve_runs();  // the last active set's flows
  bool frozen = false;                  // a point the anti-cycling rule keeps stuck
  for (int k = f + 1; k < e; ++k) frozen = frozen || st.flips[k] >= kMaxFlips;
  st.newton_iterations += iters;

  // A group whose draining side is at its minimum length holds by construction.
  auto held_at_min = [&](int k, double tl, double th) {
    const int q = gend[k];
    return (th > tl && rest_of(k - 1) <= rest_min[k - 1] * (1 + 1e-9)) ||
           (tl > th && rest_of(q) <= rest_min[q] * (1 + 1e-9));
  };
  // How far group k (its head) is off the law, from the tensions of the segments outside.
  auto law_gap = [&](int k, const auto& tens) {
    const double tl = tens(k - 1), th = tens(gend[k]), E = group_factor(k);
    return held_at_min(k, tl, th) ? 0.0 : std::max(th - E * tl, tl - E * th);
  };

  // Polish (projected Gauss-Seidel). Where the active set cycled (a point frozen stuck by
  // the anti-cycling rule, the law left violated), sweep the points one at a time: each
  // takes the transfer through it that satisfies its own law, slipping or sticking, given
  // its two segments, within their minimum lengths. Every local problem is monotone (the
  // high side's tension falls and the low side's rises as material moves towards the
  // high side), so the sweeps converge on the capstan solution; only the few solves the
  // active set left off the law pay for them.
  auto off_law = [&] {  // some free point (group) violates the law by more than tol
    for (int k = f + 1; k < e; k = gend[k] + 1) {
      if (mu_at[k] < 0) continue;
      if (law_gap(k, [&](int j) { return tension(j, rest_of(j)); }) > tol) return true;
    }
    return false;
  };
  bool polish = (!settled || frozen) && off_law();
  for (int sweep = 0; polish && sweep < kPolishSweeps; ++sweep) {
    double vmax = 0;
    for (int dir = 0; dir < 2; ++dir)  // forward, then backward (symmetric sweeps)
      for (int j = f + 1; j < e; ++j) {
        const int k = dir == 0 ? j : f + e - j;
        if (mu_at[k] < 0 || ghead[k] != gend[k]) continue;  // groups move in the active set only
        const double l0 = rest_of(k - 1), l1 = rest_of(k);  // material d moves from k-1 to k
        const double tl = tension(k - 1, l0), th = tension(k, l1);
        const double g_sign = th > ex[k] * tl + tol ? 1.0 : (tl > ex[k] * th + tol ? -1.0 : 0.0);
        if (g_sign == 0) continue;
        // g(d) = T_k(l1 + d) - e T_{k-1}(l0 - d) (high side k) or T_{k-1}(l0 - d) -
        // e T_k(l1 + d) (high side k-1); root by safeguarded Newton on the bracket.
        double lo = g_sign > 0 ? 0.0 : -(l1 - rest_min[k]);
        double hi = g_sign > 0 ? l0 - rest_min[k - 1] : 0.0;
        if (hi < lo) continue;
        auto g = [&](double d, double& dg) {
          const double a = l0 - d, b = l1 + d;
          const double ta = tension(k - 1, a), tb = tension(k, b);
          const double da = len[k - 1] > a ? ea * len[k - 1] / (a * a) : 0.0;  // -dT/dl
          const double db = len[k] > b ? -ea * len[k] / (b * b) : 0.0;         // dT/dl
          if (g_sign > 0) {
            dg = db - ex[k] * da;
            return tb - ex[k] * ta;
          }
          dg = da - ex[k] * db;
          return ta - ex[k] * tb;
        };
        double d = 0, dg = 0;
        for (int it = 0; it < 30; ++it) {
          const double r = g(d, dg);
          if (std::abs(r) <= 0.1 * tol) break;
          // g decreases with d (high side k) or increases (high side k-1): keep the bracket.
          if ((r > 0) == (g_sign > 0))
            lo = d;
          else
            hi = d;
          double dn = dg != 0 ? d - r / dg : 0.5 * (lo + hi);
          if (!(dn > lo && dn < hi)) dn = 0.5 * (lo + hi);
          if (std::abs(dn - d) <= 1e-15 * (std::abs(l0) + std::abs(l1))) {
            d = dn;
            break;
          }
          d = dn;
        }
        sig[k] += d;
        slip[k] = sig[k] > 0 ? 1 : (sig[k] < 0 ? -1 : 0);
        vmax = std::max(vmax, std::abs(d));
        ++st.polish_updates;
      }
    polish = vmax > 0 && off_law();
  }

  auto any_moved = [&] {
    for (int k = f + 1; k < e; ++k)
      if (sig[k] != 0) return true;
    return false;
  };
  // A cable that moved no material is elastic bars this step: straight to the commit.
  bool moved = any_moved();

  // Bounds. The polish and the run remainders (round-off) could leave a segment a hair below
  // its minimum (below zero length would be a huge compression and a blow-up). A shortfall
  // at round-off (a segment held at its minimum, the run's sums off by a few ulps of the
  // cable's length) is taken back from the flow that drained it, so material stays
  // conserved; scaling the whole step back for it would freeze every point of the cable
  // (barrier A's pull: a frictionless span held at 180 kN against 17 kN at its device).
  // A larger shortfall scales the step back towards sigma = 0 (feasible: the lengths the
  // step started with) until every segment keeps at least its minimum.
  if (moved) {
    double total = 0;  // [m]
    for (int k = f; k < e; ++k) total += rest[k];
    const double len_tol = 1e3 * std::numeric_limits<double>::epsilon() * total;  // [m]
    for (int k = f; k < e; ++k) {
      const double short_by = rest_min[k] - rest_of(k);
      if (short_by <= 0 || short_by > len_tol) continue;
      if (k + 1 < e && sig[k + 1] > 0)
        sig[k + 1] -= std::min(short_by, sig[k + 1]);  // drained forwards
      else if (k > f && sig[k] < 0)
        sig[k] += std::min(short_by, -sig[k]);  // drained backwards
    }
    double a = 1;
    for (int k = f; k < e; ++k) {
      const double dl = rest_of(k) - rest[k];
      if (dl < 0 && rest[k] + a * dl < rest_min[k]) a = std::max(0.0, (rest[k] - rest_min[k]) / -dl);
    }
    if (a < 1)
      for (int k = f + 1; k < e; ++k) sig[k] *= a;
  }

  // The committed lengths and tensions, each evaluated once; a segment's elastic energy
  // is 1/2 T (L - l) (zero when slack).
  double* l1 = st.lnew.data();
  double* t1 = st.work.data();
  auto commit_values = [&] {
    double en = 0;
    for (int k = f; k < e; ++k) {
      l1[k] = rest_of(k);
      t1[k] = tension(k, l1[k]);
      en += 0.5 * t1[k] * (len[k] - l1[k]);
    }
    return en;
  };
  double e_new = commit_values();

  // Energy safeguard. At fixed node positions moving material between segments can only
  // release elastic energy (a converged capstan solution does; E is convex in sigma). Where
  // the active set did not settle (a point frozen by the anti-cycling rule, the polish's
  // last sweep), the result could raise the cable's energy instead: energy from nowhere,
  // and a run that blows up. Such a step is scaled back towards sigma = 0 (stick) until it
  // releases energy.
  if (moved) {
    double e_old = 0;
    for (int k = f; k < e; ++k) e_old += 0.5 * t_start[k] * (len[k] - rest[k]);
    for (int bt = 0; bt < 8 && e_new > e_old; ++bt) {
      for (int k = f + 1; k < e; ++k) sig[k] *= 0.5;
      e_new = commit_values();
    }
    if (e_new > e_old) {
      for (int k = f + 1; k < e; ++k) sig[k] = 0, slip[k] = 0;
      e_new = commit_values();
    }
  }

  // Only a step where material moved books friction work: a sticking cable is elastic bars.
  moved = moved && any_moved();  // the safeguards may have brought it back to sticking
  if (moved) {
    // Honesty check of the solve: how far the committed state is from the capstan law.
    double v = 0, vb = 0;
    for (int k = f + 1; k < e; k = gend[k] + 1) {
      if (mu_at[k] < 0) continue;
      const double tl = t1[k - 1], th = t1[gend[k]], E = group_factor(k);
      const double vk = std::max(th - E * tl, tl - E * th);
      if (held_at_min(k, tl, th))
        vb = std::max(vb, vk);
      else
        v = std::max(v, vk);
    }
    const double rel = tmax > 0 ? v / tmax : 0;
    ++st.solves;
    if (rel > 1e-3) ++st.unconverged;
    if (tmax > 0 && vb / tmax > 1e-3) ++st.held_at_bound;
    st.worst_violation = std::max(st.worst_violation, rel);
  }
  if (divided) return commit_units(sc, s, c, moved, sig, slip, l1, t1);
  const double released = moved ? friction_work(sc, s, f, e, ea, st.rest.data(), t1, e_new) : 0.0;
  // Commit: new unstretched lengths and forces.
  for (int k = f + 1; k < e; ++k)
    if (sig[k] != 0) st.slipped[k] += std::abs(sig[k]);
  for (int k = f; k < e; ++k) {
    st.rest[k] = l1[k];
    st.tension[k] = t1[k];
    keep_start(st, k, t1[k], len[k], l1[k]);
    s.f[sc.n0[k]] += st.f_start[k];
    s.f[sc.n1[k]] -= st.f_start[k];
  }
  return released;
}

}  // namespace

double solve(const Model& m, State& s, int c) {
  return m.sliding.units[c] < m.sliding.count[c] ? solve_cable<true>(m, s, c) : solve_cable<false>(m, s, c);
}

void forces(const Model& m, State& s) {
  const SlidingCables& sc = m.sliding;
  if (!m.has(kSliding)) {
    // Sliding switched off: every point holds; plain tension-only bars.
    for (int k = 0; k < sc.segments(); ++k) {
      const Vec3 d = s.x[sc.n1[k]] - s.x[sc.n0[k]];
      const double L = d.norm(), l = s.slide.rest[k];
      const double T = L > l ? sc.ea[sc.cable[k]] * (L - l) / l : 0.0;
      s.slide.tension[k] = T;
      if (T > 0) {
        s.f[sc.n0[k]] += (T / L) * d;
        s.f[sc.n1[k]] -= (T / L) * d;
      }
    }
    return;
  }
  double work = 0;
  for (int c = 0; c < sc.size(); ++c) {
#ifndef NDEBUG
    // The solve only moves material between segments: each cable's total unstretched
    // length is conserved to round-off, and no segment goes below its minimum.
    const int e0 = sc.first[c], e1 = e0 + sc.count[c];
    double before = 0;
    for (int e = e0; e < e1; ++e) before += s.slide.rest[e];
#endif
    work += solve(m, s, c);
#ifndef NDEBUG
    double after = 0;
    for (int e = e0; e < e1; ++e) {
      after += s.slide.rest[e];
      assert(s.slide.rest[e] >= sc.rest_min[e] * (1 - 1e-9));
    }
    assert(std::abs(after - before) <= 1e-9 * before);
#endif
  }
  s.energy.sliding += work;
}

void energy(const Model& m, const State& s, Ledger& led) {
  const SlidingCables& sc = m.sliding;
  double e = 0;
  for (int k = 0; k < sc.segments(); ++k)
    e += seg_energy(sc.ea[sc.cable[k]], (s.x[sc.n1[k]] - s.x[sc.n0[k]]).norm(), s.slide.rest[k]);
  led.elastic += e;
}

// Bound from the unstretched length, initial or the state's; a segment that shortens while
// sliding stiffens down to rest_min, which limit_shortening() keeps within the scene step's
// bound.
void stiffness(const Model& m, const std::vector<double>& inv_mass, std::vector<double>& omega2, const State* s) {
  const SlidingCables& sc = m.sliding;
  const double* rest = s ? s->slide.rest.data() : sc.rest0.data();
  for (int k = 0; k < sc.segments(); ++k) {
    const double kk = sc.ea[sc.cable[k]] / rest[k];
    const double wi = inv_mass[sc.n0[k]], wj = inv_mass[sc.n1[k]];
    const double cross = std::sqrt(wi * wj);
    omega2[sc.n0[k]] += kk * (wi + cross);
    omega2[sc.n1[k]] += kk * (wj + cross);
  }
}

int limit_shortening(Model& m) {
  SlidingCables& sc = m.sliding;
  if (sc.segments() == 0) return 0;
  const int n = m.nodes.size();
  double kc = 0, zeta = 0;
  const std::vector<double> all = node_omega2(m, &kc, &zeta);
  std::vector<double> own(n, 0.0);  // the sliding segments' share of each node's bound
  stiffness(m, free_inv_mass(m), own, nullptr);
  // dt_i = 2 / sqrt(w_i) dashpot_factor(z) >= dt  <=>  w_i <= limit.
  const double d = 2 * dashpot_factor(zeta) / m.dt;
  const double limit = d * d;
  // Each node's sliding terms may grow by the factor g_i; EA / l grows as l0 / l. A node
  // that never moves has no sliding terms (own = 0) and sets no limit.
  std::vector<double> g(n, kInf);
  for (int i = 0; i < n; ++i)
    if (own[i] > 0) g[i] = std::max(1.0, (limit - (all[i] - own[i])) / own[i]);
  int raised = 0;
  for (int k = 0; k < sc.segments(); ++k) {
    const double gk = std::min(g[sc.n0[k]], g[sc.n1[k]]);
    if (!(gk < kInf)) continue;
    const double lmin = sc.rest0[k] / gk;
    if (lmin > sc.rest_min[k]) {
      sc.rest_min[k] = lmin;
      ++raised;
    }
  }
  return raised;
}

std::string stiffest_at(const Model& m, int node) {
  const SlidingCables& sc = m.sliding;
  int best = -1;
  for (int k = 0; k < sc.segments(); ++k)
    if ((sc.n0[k] == node || sc.n1[k] == node) && (best < 0 || sc.rest0[k] < sc.rest0[best])) best = k;
  if (best < 0) return "";
  char buf[256];
  std::snprintf(buf, sizeof buf, "segment %d of sliding cable '%s' (%s - %s, EA/L0 = %.4g N/m)",
                best - sc.first[sc.cable[best]], sc.name[sc.cable[best]].c_str(), m.nodes.name[sc.n0[best]].c_str(),
                m.nodes.name[sc.n1[best]].c_str(), sc.ea[sc.cable[best]] / sc.rest0[best]);
  return buf;
}

void run_summary(const Model& m, const State& s, nlohmann::json& j, std::vector<std::string>& warnings) {
  if (m.sliding.size() == 0) return;
  // Solver cost: Newton iterations per cable solve (one solve per cable and force
  // evaluation; the gravity stage opens every evaluation).
  const double solves = static_cast<double>(s.stats.calls[kStageGravity]) * m.sliding.size();
  j["sliding_newton_per_solve"] = solves > 0 ? static_cast<double>(s.slide.newton_iterations) / solves : 0.0;
  // Solves that moved material but left the capstan law violated (> 1e-3 of the peak
  // tension): the solver's known weakness, reported rather than hidden.
  j["sliding_solves"] = s.slide.solves;
  j["sliding_newton_capped"] = s.slide.newton_capped;
  j["sliding_polish_updates"] = s.slide.polish_updates;
  // Segments that may not drain as far as min_segment_ratio allows: the step's bound.
  j["sliding_step_limited_segments"] = m.sliding.step_limited;
  j["sliding_unconverged"] = s.slide.unconverged;
  j["sliding_held_at_bound"] = s.slide.held_at_bound;
  j["sliding_worst_violation"] = s.slide.worst_violation;
  if (s.slide.solves > 0 && s.slide.unconverged > s.slide.solves / 100) {
    char buf[384];
    std::snprintf(buf, sizeof buf,
                  "sliding cables: %lld of %lld solves that moved material ended with the capstan law "
                  "violated by more than 0.1 %% of the cable's peak tension (worst %.3g times it; points "
                  "held at a segment's minimum length not counted)",
                  static_cast<long long>(s.slide.unconverged), static_cast<long long>(s.slide.solves),
                  s.slide.worst_violation);
    warnings.push_back(buf);
  }
}

int sensor_find(const Model& m, Table& t, std::string& target) {
  const std::string name = t.req_string("cable");
  const int seg = t.integer("segment", 0, -1000000, 1000000);  // read either way: a known key
  int si = -1;
  for (int c = 0; c < m.sliding.size(); ++c)
    if (m.sliding.name[c] == name) si = c;
  if (si < 0) return -1;
  const int k = cable::segment_index(t, name, m.sliding.count[si], seg);
  if (k < 0) return k;
  target = "sliding cable '" + name + "', segment " + std::to_string(k);
  return m.sliding.first[si] + k;
}

double sensor_read(const Model& /*m*/, const State& s, int segment) { return s.slide.tension[segment]; }

void segments(const Model& m, ContactSet& cs) {
  for (int e = 0; e < m.sliding.segments(); ++e) cs.add(m.sliding.n0[e], m.sliding.n1[e], e);
}

double segment_force(const Model& /*m*/, const State& s, int segment) { return s.slide.tension[segment]; }

void stiffness_damping(const Model& m, State& s, double beta) {
  const SlidingCables& c = m.sliding;
  double p = 0;  // [W]
  for (int e = 0; e < c.segments(); ++e) {
    if (!(s.slide.tension[e] > 0)) continue;
    const int i = c.n0[e], j = c.n1[e];
    p += axial_damping(s.x[i], s.x[j], s.v[i], s.v[j], c.ea[c.cable[e]] / s.slide.rest[e], beta, s.f[i], s.f[j]);
  }
  s.energy.damping += p * s.dt;
}

}  // namespace nf::sliding_cable
