#include "components/ring_net.h"

// Design note.
//
// Geometry. A ring of diameter D is represented by its 4 contact points with its
// neighbours, at 45 degrees (SW, SE, NE, NW) on a circle of radius D/2: a square of side
// D/sqrt(2) whose diagonals are D. In alternated rows (in-row spacing D sqrt(2), row
// spacing D/sqrt(2), odd rows shifted by D/sqrt(2)) the NE point of a ring is the SW point
// of a ring of the next row, and so on: the rings are the black cells of a checkerboard
// and all contact points lie on one square lattice of pitch D/sqrt(2). Node [i, j] of the
// lattice is named "<net>[i,j]" (one name per node, shared or not, no alias rule to learn);
// ring c of row r is the cell with SW corner [2c + r%2, r].
//
// Linkages. Sides and diagonals (their rest length is the initial distance) carry the
// ring's resistance to changing shape (wire bending), in tension and compression; the
// perimeter is the wire itself: its length is the sum of the 4 side distances (the polygon
// of the contact points), its rest length the wire length pi D, so it is slack (2 sqrt(2) D
// < pi D) until the ring is stretched into a polygon as long as its wire: the
// bending-to-tension transition. Its tension T acts along every side on the side's end
// nodes (a frictionless loop). All 7 laws are 1D elastoplastic with linear kinematic
// hardening; the perimeter is tension only and by default elastic, stiffness E A_b / (pi D)
// with A_b = windings pi d_w^2 / 4. A bending law may yield at a lower force in compression
// (`side_compression_yield`): the contact points are fixed on the wire, and a cap on
// closing them up stands in for neighbours that slide along it (default: symmetric).
//
// Ring tension and rupture. The ring breaks when its perimeter tension T (the wire's) exceeds
// the ultimate tension: what the source calls the "ultimate tension along the ring
// perimeter". In 2-point traction the pull is then 2 T_ult plus what the bending linkages
// still carry, the flattening force (+9 % for R275). The strand tension T + the largest side
// force (a side acts on the same nodes along the same chord) is kept for information: in
// 2-point traction the pull is twice it. It is not the rupture criterion: a side linkage
// stands for bending, and its hardening keeps growing after the strand is straight, so in a
// net stretched into rectangles it added up to 20 % to the load of the long strands.
// A broken ring carries nothing (its nodes stay, shared with its neighbours); the energy
// it releases goes to the ledger's net_plastic term, which holds the plastic work of the
// linkages and these rupture energies: its elastic energy at the breaking configuration,
// plus the kinetic energy the closing half-kick of its forces would have given its nodes
// (the integrator's share of a force that vanishes within a step; without it the ledger
// drifts by about v f dt / 2 per node and rupture, 0.8 % in a 100 m/s test at 1e-5 s).
//
// Energy. Plastic work per increment is exact for the bilinear law:
// fy |d ep| + hp (ep_new^2 - ep_old^2) / 2, with fy the threshold crossed (the second term
// is the energy locked in the kinematic hardening, recoverable only by reverse yielding),
// so elastic (1/2 f^2 / k per linkage) + net_plastic equals the work done on the linkages.
//
// Placement ([[ring_net]]). Either `origin` (node [0,0]), `u` (along the rows) and `v`
// (across them), or `between = ["P1", "P2"]`: v is P1's axis (base -> head), u the line
// from P1's base to P2's base with its v component removed, and node [0,0] sits at
// P1.base + side_gap u + bottom_gap v. side_gap [m] defaults to centring the net's width
// 2 N D/sqrt(2) in the span between the two axes (an error when it does not fit);
// bottom_gap [m] defaults to 0 (the bottom border at the height of P1's base). Either way
// `height` [m] (default: the natural R D/sqrt(2)) sets the distance from the bottom border
// to the top border: the lattice is then compressed across the rows (pitch height / R
// along v, still D/sqrt(2) along u), so the rings start as rectangles, slack across the
// rows, with the same wire (perimeter rest length pi D): a net taller than its posts
// installed between the upper and lower cables. Sides and diagonals take their rest
// lengths from this initial shape (stress-free start); height is limited to [R D/sqrt(2) / 2,
// R D/sqrt(2)].
//
// Route groups. Each net registers the ordered node lists "<net>.top", "<net>.bottom",
// "<net>.left", "<net>.right" (its border lists, RingNetInfo) and "<net>.row:J" (lattice row
// j by increasing i), each also as "<group>:rev"; a cable or sliding cable route may name
// them instead of listing the nodes.
//
// Calibration rule (derive()): see docs/models/ring_net.md, "Default ring types and how they were
// chosen". With T_ref = the ultimate tension (or the bundle at 1854 MPa when there is no
// rupture) and the slenderness ratio s = (d_w / D) / (2 mm / 275 mm) (bending strength
// over tensile strength scales as d_w/D):
//   flattening force  F_flat = kFlatShare s 2 T_ref       (2-point force, end of bending)
//   side yield        kSideShare F_flat,  diagonal yield kDiagShare F_flat
//   elastic stiffness yield / (kYieldStrain x rest length), hardening tangent kSideHard k,
//   kDiagHard k; perimeter elastic, E A_b / (pi D).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <utility>
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>  // AVX-512 mask types for the 8-lane kernel
#endif

#include "base/axial_damping.h"
#include "base/format.h"
#include "base/json_number.h"

namespace nf {

namespace ring_net {

namespace {

constexpr double kSqrt2 = std::numbers::sqrt2;
constexpr double kPi = std::numbers::pi;

// Calibration constants (docs/models/ring_net.md, "Default ring types and how they were chosen").
constexpr double kRefSlenderness = 0.002 / 0.275;  // d_w / D of R275
constexpr double kFlatShare = 0.08;                // F_flat / (2 T_ult) for R275
constexpr double kSideShare = 0.40;                // side yield / F_flat
constexpr double kDiagShare = 0.10;                // diagonal yield / F_flat
constexpr double kYieldStrain = 0.01;              // elastic limit of sides and diagonals [-]
constexpr double kSideHard = 0.02;                 // side post-yield tangent / elastic stiffness
constexpr double kDiagHard = 0.002;                // diagonal post-yield tangent / elastic stiffness
constexpr double kRefStrength = 1854e6;            // [Pa] R275's T_ult / bundle area (4 x 2 mm)

// Plastic modulus of a law from its post-yield tangent.
void set_hp(RingLaw& l) { l.hp = l.k2 > 0 ? l.k * l.k2 / (l.k - l.k2) : 0; }

// Loop order: sides (a, b), then diagonals.
constexpr int kA[6] = {0, 1, 2, 3, 0, 1};
constexpr int kB[6] = {1, 2, 3, 0, 2, 3};

// Elastoplastic bar, tension and compression: force [N] at elongation e [m] (from the
// rest length); updates the plastic elongation ep and adds the plastic work to work.
inline double bar_law(double e, double& ep, const RingLaw& l, bool plastic, double& work) {
  double f = l.k * (e - ep);
  if (!plastic) return f;
  const double xi = f - l.hp * ep;               // force relative to the back force
  if (!(xi > l.fy) && !(-xi > l.fyc)) return f;  // one branch, taken by nearly every linkage
  const double fy = xi > 0 ? l.fy : l.fyc;       // the threshold crossed
  const double dep = (xi - std::copysign(fy, xi)) / (l.k + l.hp);
  const double ep1 = ep + dep;
  work += fy * std::abs(dep) + 0.5 * l.hp * (ep1 * ep1 - ep * ep);
  ep = ep1;
  return l.k * (e - ep);
}

// Tension-only perimeter (forward yielding only): tension [N] at elongation e [m].
inline double loop_law(double e, double& ep, const RingLaw& l, bool plastic, double& work) {
  double f = l.k * (e - ep);
  if (f <= 0) return 0;
  if (!plastic) return f;
  const double xi = f - l.hp * ep;
  if (xi > l.fy) {
    const double dep = (xi - l.fy) / (l.k + l.hp);
    const double ep1 = ep + dep;
    work += l.fy * dep + 0.5 * l.hp * (ep1 * ep1 - ep * ep);
    ep = ep1;
    f = l.k * (e - ep);
  }
  return f;
}

// Elastic energy [J] of one intact ring at positions x, plastic elongations ep (kRingStride
// apart).
double ring_elastic(const RingNets& rn, int r, const Vec3* x, const double* ep) {
  const RingType& t = rn.types[rn.type[r]];
  const int* q = &rn.node[4 * r];
  double e = 0, per = 0;
  for (int k = 0; k < 6; ++k) {
    const double len = (x[q[kB[k]]] - x[q[kA[k]]]).norm();
    if (k < 4) per += len;
    const RingLaw& l = k < 4 ? t.side : t.diagonal;
    const double f = l.k * (len - rn.rest_of(r, k) - ep[kRingStride * k]);
    e += 0.5 * f * f / l.k;
  }
  const double tp = t.perimeter.k * (per - t.wire_length - ep[kRingStride * 6]);
  if (tp > 0) e += 0.5 * tp * tp / t.perimeter.k;
  return e;
}

// Lattice cell (ci, cj) is a ring of a net of R rows of N rings: its ring (row, col), or
// false.
bool cell_ring(int ci, int cj, int R, int N, int& col) {
  if (cj < 0 || cj >= R) return false;
  const int s = ci - (cj & 1);
  if (s < 0 || (s & 1) || s / 2 >= N) return false;
  col = s / 2;
  return true;
}

Range positive_or_inf() { return {0, kInf, true, false, true}; }

// Reads a [[ring_type]]: the bundle is required, the laws default to the calibration rule.
RingType read_type(Table& t, const std::string& name) {
  const double d = t.req_number("diameter", Range::open_closed(0, 10));         // [m]
  const int nw = t.req_integer("windings", 1, 1000);                            // [-]
  const double dw = t.req_number("wire_diameter", Range::open_closed(0, 0.1));  // [m]
  const double e = t.number("wire_youngs", 200e9, Range::positive());           // [Pa]
  const double rho = t.number("density", 7850, Range::positive());              // [kg/m^3]
  const double tu = t.req_number("ultimate_tension", positive_or_inf());        // [N]
  RingType r = derive(name, d, nw, dw, e, rho, tu);
  auto law = [&](const char* what, RingLaw& l, bool bending) {
    const std::string w = what;
    if (bending) l.k = t.number(w + "_stiffness", l.k, Range::positive());  // [N/m]
    l.fy = t.number(w + "_yield", l.fy, positive_or_inf());                 // [N]
    // [N] a bending linkage may yield sooner in compression: a ring whose neighbours
    // slide along its wire lets two contact points close up at little cost.
    l.fyc = bending ? t.number(w + "_compression_yield", l.fy, positive_or_inf()) : l.fy;
    l.k2 = t.number(w + "_hardening", l.k2, Range::non_negative());  // [N/m]
    if (!(l.k2 < l.k)) {
      t.error(w + "_hardening", "expected a post-yield stiffness below the elastic stiffness " + std::to_string(l.k) +
                                    " N/m, got " + std::to_string(l.k2));
      l.k2 = 0;
    }
    set_hp(l);
  };
  law("side", r.side, true);
  law("diagonal", r.diagonal, true);
  law("perimeter", r.perimeter, false);
  return r;
}

// Adds the ring type named `name` to the Model (once); its index, or -1 when unknown.
int type_index(ModelBuilder& b, const std::vector<RingType>& scene_types, const std::string& name) {
  std::vector<RingType>& types = b.m.rings.types;
  for (int i = 0; i < static_cast<int>(types.size()); ++i)
    if (types[i].name == name) return i;
  const RingType* t = nullptr;
  for (const RingType& s : scene_types)
    if (s.name == name) t = &s;
  const bool built_in = !t;
  if (!t) t = builtin(name);
  if (!t) return -1;
  types.push_back(*t);
  types.back().builtin = built_in;
  return static_cast<int>(types.size()) - 1;
}

}  // namespace

RingType derive(const std::string& name, double diameter, int windings, double wire_diameter, double wire_youngs,
                double density, double ultimate_tension) {
  RingType r;
  r.name = name;
  r.diameter = diameter;
  r.windings = windings;
  r.wire_diameter = wire_diameter;
  r.wire_youngs = wire_youngs;
  r.density = density;
  r.ultimate_tension = ultimate_tension;
  r.bundle_area = windings * kPi * wire_diameter * wire_diameter / 4;
  r.wire_length = kPi * diameter;
  r.mass = density * r.wire_length * r.bundle_area;

  const double t_ref = ultimate_tension < kInf ? ultimate_tension : kRefStrength * r.bundle_area;
  const double slender = (wire_diameter / diameter) / kRefSlenderness;
  const double f_flat = kFlatShare * slender * 2 * t_ref;
  const double side_len = diameter / kSqrt2;

  r.side.fy = r.side.fyc = kSideShare * f_flat;
  r.side.k = r.side.fy / (kYieldStrain * side_len);
  r.side.k2 = kSideHard * r.side.k;
  r.diagonal.fy = r.diagonal.fyc = kDiagShare * f_flat;
  r.diagonal.k = r.diagonal.fy / (kYieldStrain * diameter);
  r.diagonal.k2 = kDiagHard * r.diagonal.k;
  r.perimeter.k = wire_youngs * r.bundle_area / r.wire_length;
  r.perimeter.fy = r.perimeter.fyc = kInf;
  r.perimeter.k2 = 0;
  set_hp(r.side);
  set_hp(r.diagonal);
  set_hp(r.perimeter);
  return r;
}

const RingType* builtin(const std::string& name) {
  // R275 (barrier A): 4 windings of 2 mm wire, T_ult = 23.3 kN (from the 3 x 3 panel test;
  // 12.57 mm^2 at 1854 MPa). R350 (barrier B, assumption): 5 windings of 3 mm wire, T_ult
  // scaled from R275 by the bundle area (35.34 mm^2 at 1854 MPa = 65.5 kN).
  static const RingType r275 = derive("R275", 0.275, 4, 0.002, 200e9, 7850, 23.3e3);
  static const RingType r350 = derive("R350", 0.350, 5, 0.003, 200e9, 7850, 23.3e3 * (5 * 9.0) / (4 * 4.0));
  if (name == "R275") return &r275;
  if (name == "R350") return &r350;
  return nullptr;
}

std::string node_name(const std::string& net, int i, int j) {
  return net + "[" + std::to_string(i) + "," + std::to_string(j) + "]";
}

void build(Table& root, ModelBuilder& b) {
  std::vector<RingType> scene_types;
  for (Table& t : root.tables("ring_type")) {
    const std::string name = t.req_string("name");
    RingType r = read_type(t, name);
    t.finish();
    if (b.claim_name(t, "name", "ring_type", name)) scene_types.push_back(std::move(r));
  }

  RingNets& rn = b.m.rings;
  for (Table& t : root.tables("ring_net")) {
    RingNetInfo net;
    net.name = t.req_string("name");
    const std::string type = t.req_string("type");
    net.rows = t.req_integer("rows", 1, 100000);
    net.rings_per_row = t.req_integer("rings_per_row", 1, 100000);
    // Placement: origin / u / v, or between two posts (see the design note above).
    const bool between = t.has("between");
    std::vector<std::string> posts;
    Vec3 u = Vec3::UnitX(), v = Vec3::UnitZ();
    if (between) {
      posts = t.req_string_list("between", 2);
      for (const char* k : {"origin", "u", "v"})
        if (t.has(k)) t.error(k, "give either 'between' (two posts) or 'origin' / 'u' / 'v', not both");
    } else {
      net.origin = t.req_vec3("origin");  // [m] node [0,0]
      u = t.vec3("u", Vec3::UnitX());     // along the rows
      v = t.vec3("v", Vec3::UnitZ());     // across the rows
      for (const char* k : {"bottom_gap", "side_gap"})
        if (t.has(k)) t.error(k, "'" + std::string(k) + "' places a net given by 'between' (two posts)");
    }
    const bool has_side = t.has("side_gap"), has_height = t.has("height");
    const double bottom_gap = t.number("bottom_gap", 0, Range::any());       // [m] along v
    const double side_gap = t.number("side_gap", 0, Range::non_negative());  // [m] along u
    const double height = t.number("height", 0, Range::positive());          // [m] along v
    t.finish();
    if (t.failed()) continue;  // reported: build nothing from a bad table
    if (!b.claim_name(t, "name", "ring_net", net.name)) continue;
    const int ti = type_index(b, scene_types, type);
    if (ti < 0) {
      std::string known = "R275, R350";
      for (const RingType& s : scene_types) known += ", " + s.name;
      t.error("type", "unknown ring type " + nf::quoted(type) + " (known: " + known + ")");
      continue;
    }
    const double pitch_u = rn.types[ti].diameter / kSqrt2;  // [m] lattice spacing along u
    const double natural_height = net.rows * pitch_u;       // [m] the square lattice's
    if (has_height && !(height <= natural_height * (1 + 1e-9) && height >= 0.5 * natural_height)) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "expected a height between %.4g m and %.4g m (half to all of the %d rows' "
                    "natural height %d x D/sqrt(2)), got %.4g m",
                    0.5 * natural_height, natural_height, net.rows, net.rows, height);
      t.error("height", buf);
      continue;
    }
    // Pitch across the rows: the natural D/sqrt(2), or the height shared by the rows.
    const double pitch_v = has_height ? height / net.rows : pitch_u;
    if (between) {
      if (posts.size() != 2) {
        if (!posts.empty()) t.error("between", "expected exactly 2 posts, got " + std::to_string(posts.size()));
        continue;
      }
      int pi[2];
      bool found = true;
      for (int k = 0; k < 2; ++k) {
        pi[k] = -1;
        for (int p = 0; p < b.m.posts.size(); ++p)
          if (b.m.posts.name[p] == posts[k]) pi[k] = p;
        if (pi[k] < 0) {
          t.error("between", "unknown post " + nf::quoted(posts[k]) + " (define it in a [[post]] table before)");
          found = false;
        }
      }
      if (!found) continue;
      const Posts& P = b.m.posts;
      v = (P.q0[pi[0]] * Vec3::UnitZ()).normalized();  // along the first post
      const Vec3 d = P.base0[pi[1]] - P.base0[pi[0]];
      u = d - d.dot(v) * v;          // the bases' line, normal to v
      const double span = u.norm();  // [m] between the two axes
      const double width = 2 * net.rings_per_row * pitch_u;
      if (!(span > 0)) {
        t.error("between", "the posts " + nf::quoted(posts[0]) + " and " + nf::quoted(posts[1]) +
                               " stand on one line along the first post's axis: no span between them");
        continue;
      }
      const double gap = has_side ? side_gap : 0.5 * (span - width);
      if (gap < 0 || gap + width > span * (1 + 1e-9)) {
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "the net (%d rings per row: %.4g m wide) with a side gap of %.4g m does not fit "
                      "the %.4g m between posts '%s' and '%s'",
                      net.rings_per_row, width, gap, span, posts[0].c_str(), posts[1].c_str());
        t.error(has_side ? "side_gap" : "rings_per_row", buf);
        continue;
      }
      u /= span;
      net.origin = P.base0[pi[0]] + gap * u + bottom_gap * v;
    }
    const bool u_ok = u.norm() > 0 && std::isfinite(u.norm()), v_ok = v.norm() > 0 && std::isfinite(v.norm());
    if (!u_ok || !v_ok) {
      t.error(u_ok ? "v" : "u", "expected a non-zero direction of finite length");
      continue;
    }
    u.normalize();
    v.normalize();
    if (std::abs(u.dot(v)) > 1e-6) {
      t.error("v", "u and v must be perpendicular (u.v = " + std::to_string(u.dot(v)) + ")");
      continue;
    }
    const long n_ring = static_cast<long>(net.rows) * net.rings_per_row;
    if (n_ring > 1000000) {
      t.error("rows", "net too large (more than 1,000,000 rings)");
      continue;
    }
    const RingType& rt = rn.types[ti];
    net.type = ti;
    net.u = u;
    net.v = v;
    net.pitch = pitch_u;
    const int R = net.rows, N = net.rings_per_row;
    const int ni = 2 * N + 1, nj = R + 1;

    // Nodes in lattice order; share[] counts the rings at each node.
    std::vector<int> id(static_cast<size_t>(ni) * nj, -1);
    std::vector<uint8_t> share(id.size(), 0);
    bool ok = true;
    for (int j = 0; j < nj && ok; ++j)
      for (int i = 0; i < ni; ++i) {
        int col = 0, n = 0;
        for (int dj = -1; dj <= 0; ++dj)
          for (int di = -1; di <= 0; ++di) n += cell_ring(i + di, j + dj, R, N, col);
        if (n == 0) continue;
        const std::string nn = node_name(net.name, i, j);
        if (b.find_node(nn) >= 0) {
          t.error("name", "a node named " + nf::quoted(nn) + " already exists: choose another net name");
          ok = false;
          break;
        }
        const Vec3 x = net.origin + (pitch_u * i) * u + (pitch_v * j) * v;
        id[j * ni + i] = b.add_node(nn, x, 0, NodeKind::kNet);
        share[j * ni + i] = static_cast<uint8_t>(n);
      }
    if (!ok) continue;
    auto at = [&](int i, int j) { return id[j * ni + i]; };
    auto free_at = [&](int i, int j) { return share[j * ni + i] == 1; };

    net.first_ring = rn.size();
    net.n_rings = static_cast<int>(n_ring);
    const int net_index = static_cast<int>(rn.nets.size());
    for (int r = 0; r < R; ++r)
      for (int c = 0; c < N; ++c) {
        const int i0 = 2 * c + (r & 1), j0 = r;
        const int q[4] = {at(i0, j0), at(i0 + 1, j0), at(i0 + 1, j0 + 1), at(i0, j0 + 1)};
        for (int k = 0; k < 4; ++k) {
          rn.node.push_back(q[k]);
          b.m.nodes.mass[q[k]] += rt.mass / 4;
        }
        rn.type.push_back(ti);
        rn.rest.resize(linkage_size(rn.size(), 6), 0.0);
        for (int k = 0; k < 6; ++k)
          rn.rest[linkage_at(rn.size() - 1, k, 6)] = (b.m.nodes.x0[q[kB[k]]] - b.m.nodes.x0[q[kA[k]]]).norm();
        rn.net.push_back(net_index);
      }

    // Border lists.
    for (int i = 0; i < 2 * N; ++i) net.bottom.push_back(at(i, 0));
    const int top0 = (R - 1) & 1;
    for (int i = top0; i < top0 + 2 * N; ++i) net.top.push_back(at(i, R));
    auto side = [&](std::vector<int>& list, int r, int i) {
      for (int j = r; j <= r + 1; ++j)
        if (free_at(i, j) && (list.empty() || list.back() != at(i, j))) list.push_back(at(i, j));
    };
    for (int r = 0; r < R; ++r) {
      side(net.left, r, r & 1);
      side(net.right, r, 2 * (N - 1) + (r & 1) + 1);
    }
    // Route groups: the borders, and every lattice row j (its nodes by increasing i);
    // each also reversed as "<group>:rev".
    const std::pair<const char*, const std::vector<int>*> borders[] = {
        {".top", &net.top}, {".bottom", &net.bottom}, {".left", &net.left}, {".right", &net.right}};
    for (const auto& [sfx, list] : borders)
      if (!b.add_group(net.name + sfx, *list))
        t.error("name",
                "a point or group named " + nf::quoted(net.name + sfx) + " already exists: choose another net name");
    for (int j = 0; j < nj; ++j) {
      std::vector<int> row;
      for (int i = 0; i < ni; ++i)
        if (at(i, j) >= 0) row.push_back(at(i, j));
      b.add_group(net.name + ".row:" + std::to_string(j), row);
    }
    rn.nets.push_back(std::move(net));
  }
}

uint32_t effects(const Model& m) {
  const RingNets& rn = m.rings;
  if (rn.size() == 0) return 0;
  uint32_t e = 0;
  for (const RingNetInfo& net : rn.nets) {
    const RingType& t = rn.types[net.type];
    if (t.side.fy < kInf || t.diagonal.fy < kInf || t.perimeter.fy < kInf || t.side.fyc < kInf || t.diagonal.fyc < kInf)
      e |= kPlasticity;
    if (t.ultimate_tension < kInf) e |= kRupture;
  }
  return e;
}

int count(const Model& m) { return m.rings.size(); }

void describe(const Model& m, std::vector<KitRow>& rows) {
  const RingNets& rn = m.rings;
  for (const RingType& t : rn.types) {
    std::string spec = "D = " + fmt::mm(t.diameter, 0) + ", " + std::to_string(t.windings) + " windings of \u00d8 " +
                       fmt::fixed(t.wire_diameter * 1e3, 1) + " mm wire, ultimate ring tension " +
                       fmt::force(t.ultimate_tension) + ", wire E = " + fmt::pascal(t.wire_youngs) + ", " +
                       fmt::sig(t.mass, 3) + " kg per ring";
    auto law = [](const char* what, const RingLaw& l) {
      return std::string(what) + " k = " + fmt::stiffness(l.k) + ", F_y = " + fmt::force(l.fy);
    };
    spec += "; linkages: " + law("side", t.side) + "; " + law("diagonal", t.diagonal);
    if (t.builtin) spec += " (built-in type)";
    rows.push_back({"Ring type", t.name, "\u2014", spec});
  }
  for (const RingNetInfo& n : rn.nets) {
    const RingType& t = rn.types[n.type];
    KitRow row{"Ring net", n.name, std::to_string(n.n_rings) + " rings", ""};
    row.spec = "type " + t.name + ", ring D = " + fmt::mm(t.diameter) + ", " + std::to_string(n.rows) +
               " rows \u00d7 " + std::to_string(n.rings_per_row) + " rings, about " +
               fmt::fixed(2 * n.rings_per_row * n.pitch, 2) + " m \u00d7 " + fmt::fixed(n.rows * n.pitch, 2) + " m";
    row.values = {{"opening_m", t.diameter}};  // the mesh opening a block is compared with
    rows.push_back(row);
  }
}

void init_state(const Model& m, State& s) {
  const int n = m.rings.size();
  RingNetState& st = s.ring;
  st.plastic.assign(linkage_size(n, 7), 0.0);
  st.perimeter.assign(n, 0.0);
  st.tension.assign(n, 0.0);
  st.peak.assign(n, 0.0);
  st.broken.assign(n, 0);
  st.broken_t.assign(n, kInf);
  st.peak_all = 0;
  st.peak_ring = -1;
  st.n_broken = 0;
}

namespace {

// One pass over the rings: what every ring reads, and the accumulators it adds to (in ring
// order, so that the lane path below gives the same sums as the ring-by-ring one).
struct Pass {
  const RingNets& rn;
  RingNetState& st;
  const State& s;
  const Vec3* x;
  Vec3* f;
  bool plastic_on, rupture_on;
  double work = 0;              // [J]
  double peak_all, peak_phase;  // [N]
  int peak_ring;
};

// Bookkeeping of intact ring r, whose perimeter tension is tp [N] and side forces fk [N]:
// its tension records; false when it ruptures now (then break_ring, not the scatter).
[[gnu::always_inline]] inline bool record_ring(Pass& p, int r, double tp, const double fk[4]) {
  RingNetState& st = p.st;
  st.perimeter[r] = tp;
  st.tension[r] = tp + std::max(std::max(fk[0], fk[1]), std::max(fk[2], fk[3]));
  p.peak_phase = std::max(p.peak_phase, tp);
  if (tp > st.peak[r]) {
    st.peak[r] = tp;
    if (tp > p.peak_all) {
      p.peak_all = tp;
      p.peak_ring = r;
    }
  }
  return !(p.rupture_on && tp > p.rn.types[p.rn.type[r]].ultimate_tension);
}

// Ring r breaks: it carries nothing from now on. The energy released is its elastic energy
// here plus the kinetic energy the closing half-kick of its node forces fn [N] would have
// given its nodes (what the integrator no longer does; O(dt), but at a rupture the force
// jump is large): 1/2 m (|v + h f/(2m)|^2 - |v|^2), v the half-step velocity.
void break_ring(Pass& p, int r, const Vec3 fn[4]) {
  RingNetState& st = p.st;
  const State& s = p.s;
  const int* q = &p.rn.node[4 * r];
  st.broken[r] = 1;
  st.broken_t[r] = s.t;
  ++st.n_broken;
  double released = ring_elastic(p.rn, r, p.x, &st.plastic[linkage_at(r, 0, 7)]);
  for (int i = 0; i < 4; ++i) {
    const double w = s.inv_mass[q[i]];
    if (w > 0) released += 0.5 * s.dt * s.v[q[i]].dot(fn[i]) + 0.125 * s.dt * s.dt * w * fn[i].squaredNorm();
  }
  p.work += released;
  st.perimeter[r] = st.tension[r] = 0;
}

// Ring r alone: gather 4 nodes, 7 laws, scatter 4 forces.
void ring_one(Pass& p, int r) {
  const int* q = &p.rn.node[4 * r];
  const Vec3* x = p.x;
  const Vec3 pt[4] = {x[q[0]], x[q[1]], x[q[2]], x[q[3]]};
  Vec3 d[6];
  double len[6], fk[6];
  const RingType& t = p.rn.types[p.rn.type[r]];
  double* ep = &p.st.plastic[linkage_at(r, 0, 7)];  // kRingStride apart
  const double* l0 = &p.rn.rest[linkage_at(r, 0, 6)];
  // Unrolled, so that kA / kB fold to constants and fn stays in registers (a rolled loop
  // accumulates through memory: store-to-load chains, a third of the kernel's time).
#pragma GCC unroll 6
  for (int k = 0; k < 6; ++k) {
    d[k] = pt[kB[k]] - pt[kA[k]];
    len[k] = d[k].norm();
    fk[k] =
        bar_law(len[k] - l0[kRingStride * k], ep[kRingStride * k], k < 4 ? t.side : t.diagonal, p.plastic_on, p.work);
  }
  const double per = len[0] + len[1] + len[2] + len[3];
  const double tp = loop_law(per - t.wire_length, ep[kRingStride * 6], t.perimeter, p.plastic_on, p.work);
  Vec3 fn[4] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
#pragma GCC unroll 6
  for (int k = 0; k < 6; ++k) {
    if (!(len[k] > 0)) continue;
    const Vec3 fe = ((k < 4 ? fk[k] + tp : fk[k]) / len[k]) * d[k];
    fn[kA[k]] += fe;
    fn[kB[k]] -= fe;
  }
  if (!record_ring(p, r, tp, fk)) return break_ring(p, r, fn);
  for (int i = 0; i < 4; ++i) p.f[q[i]] += fn[i];
}

// Rings in SIMD lanes, one ring per lane (components/ring_net_lanes.inc, compiled for AVX
// with 4 lanes and for AVX-512 with 8, run where the CPU has them, chosen at run time): the
// same operations in the same order as ring_one (no FMA), so forces, plastic elongations
// and the ledger are bit-identical (tests/unit/ring_net_test.cpp,
// RingNetDynamics.LanesMatchRingByRing). The laws run on all lanes with their elastic
// branch; a lane where one yields runs its laws again with ring_one's code. The rings must
// be intact and of one type. limit_bench BM_RingKernel on barrier A's impact: 35.7 ns per
// ring one by one, 20.1 in 4 lanes, 16.3 in 8 (two SSE2 lanes were no faster than one by
// one: the gathers ate the gain).
#if defined(__x86_64__) && defined(__GNUC__)
#define NF_RING_LANES 1
#pragma GCC push_options
#pragma GCC target("avx")
namespace avx {
constexpr int W = 4;
static_assert(W == kRingStride);
using V = double __attribute__((vector_size(32)));  // GCC vector extension
using M = decltype(V{} > V{});                      // comparison masks: all bits set in a true lane
[[gnu::always_inline]] inline V vsqrt(V a) { return __builtin_ia32_sqrtpd256(a); }
[[gnu::always_inline]] inline int lanes_set(M mask) { return __builtin_ia32_movmskpd256(reinterpret_cast<V>(mask)); }
// Linkage k of the W rings from a linkage array of K per ring: one unaligned load.
[[gnu::always_inline]] inline V load_k(const double* a, int k, int /*K*/) {
  V v;
  std::memcpy(&v, a + kRingStride * k, sizeof v);
  return v;
}
#include "components/ring_net_lanes.inc"
}  // namespace avx
#pragma GCC pop_options

// Rings r0 .. r0 + 7 in AVX-512 lanes (8 doubles): twice the square roots and divisions
// per instruction where the CPU runs 512-bit ones at full width. The same code as the
// 4 lanes, without FMA contraction (AVX-512 has FMA; a fused a b + c rounds once, the
// ring-by-ring code twice), so the bits are the same.
#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq")
#pragma GCC optimize("fp-contract=off")
namespace avx512 {
constexpr int W = 8;
static_assert(W == 2 * kRingStride);
using V = double __attribute__((vector_size(64)));
using M = decltype(V{} > V{});
// (the builtin, not _mm512_sqrt_pd: its undefined pass-through trips -Wuninitialized)
[[gnu::always_inline]] inline V vsqrt(V a) {
  return __builtin_ia32_sqrtpd512_mask(a, a, static_cast<__mmask8>(-1), _MM_FROUND_CUR_DIRECTION);
}
[[gnu::always_inline]] inline int lanes_set(M mask) {
  return __builtin_ia32_cvtq2mask512(reinterpret_cast<__v8di>(mask));  // vpmovq2m (AVX-512 DQ)
}
// Linkage k of the W rings: the two groups of kRingStride rings lie K kRingStride apart.
[[gnu::always_inline]] inline V load_k(const double* a, int k, int K) {
  using H = double __attribute__((vector_size(32)));
  H lo, hi;
  std::memcpy(&lo, a + kRingStride * k, sizeof lo);
  std::memcpy(&hi, a + kRingStride * (K + k), sizeof hi);
  return __builtin_shufflevector(lo, hi, 0, 1, 2, 3, 4, 5, 6, 7);
}
#include "components/ring_net_lanes.inc"
}  // namespace avx512
#pragma GCC pop_options

// Whether this CPU runs AVX, AVX-512 (asked once; __builtin_cpu_init first, as a static
// initializer elsewhere may call this before libgcc's own).
bool have_avx() {
  static const bool yes = (__builtin_cpu_init(), __builtin_cpu_supports("avx"));
  return yes;
}
bool have_avx512() {
  static const bool yes =
      (__builtin_cpu_init(), __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq"));
  return yes;
}
#endif

using Kernel = void (*)(Pass&, int);

// Rings r .. r + w - 1 through kernel if they are intact and of one type; false if not.
template <int w, Kernel kernel>
inline bool group(Pass& p, int r) {
  const uint8_t* broken = p.st.broken.data();
  const int* type = p.rn.type.data();
  for (int j = 0; j < w; ++j)
    if (broken[r + j] || type[r + j] != type[r]) return false;
  kernel(p, r);
  return true;
}

// One pass over the rings: groups of w through kernel where they are intact and of one
// type, the others (and the rings left at the end) in groups of w2 through kernel2, the
// rest one by one; always in ring order.
template <int w, Kernel kernel, int w2, Kernel kernel2>
void pass(const Model& m, State& s) {
  const int n = m.rings.size();
  RingNetState& st = s.ring;
  Pass p{m.rings,         st,  s,           s.x.data(),    s.f.data(),  m.has(kPlasticity),
         m.has(kRupture), 0.0, st.peak_all, st.peak_phase, st.peak_ring};
  const uint8_t* broken = st.broken.data();
  auto narrow = [&](int r, int count) {  // rings r .. r + count - 1 (count a multiple of w2)
    for (int h = r; h < r + count; h += w2)
      if (!group<w2, kernel2>(p, h))
        for (int j = h; j < h + w2; ++j)
          if (!broken[j]) ring_one(p, j);
  };
  int r = 0;
  for (; r + w <= n; r += w)
    if (!group<w, kernel>(p, r)) narrow(r, w);
  const int tail = (n - r) / w2 * w2;
  narrow(r, tail);
  for (r += tail; r < n; ++r)
    if (!broken[r]) ring_one(p, r);
  st.peak_all = p.peak_all;
  st.peak_phase = p.peak_phase;
  st.peak_ring = p.peak_ring;
  s.energy.net_plastic += p.work;
}

}  // namespace

int forces_lanes(const Model& m, State& s, int lanes) {
#ifdef NF_RING_LANES
  if (lanes >= 8 && have_avx512()) return pass<8, avx512::ring_lanes, 4, avx::ring_lanes>(m, s), 8;
  if (lanes >= 4 && have_avx()) return pass<4, avx::ring_lanes, 1, ring_one>(m, s), 4;
#endif
  pass<1, ring_one, 1, ring_one>(m, s);
  return 1;
}

// Hot loop: as many lanes as the CPU has.
void forces(const Model& m, State& s) { forces_lanes(m, s, 8); }

void energy(const Model& m, const State& s, Ledger& led) {
  const RingNets& rn = m.rings;
  double e = 0;
  for (int r = 0; r < rn.size(); ++r)
    if (!s.ring.broken[r]) e += ring_elastic(rn, r, s.x.data(), s.ring.plastic.data() + linkage_at(r, 0, 7));
  led.elastic += e;
}

void segments(const Model& m, ContactSet& cs) {
  for (int r = 0; r < m.rings.size(); ++r)
    for (int k = 0; k < 4; ++k) cs.add(m.rings.node[4 * r + k], m.rings.node[4 * r + (k + 1) % 4], r, r);
}

double segment_force(const Model& /*m*/, const State& s, int ring) {
  return s.ring.broken[ring] ? 0.0 : s.ring.tension[ring];
}

void stiffness_damping(const Model& m, State& s, double beta) {
  const RingNets& rn = m.rings;
  double p = 0;  // [W]
  for (int r = 0; r < rn.size(); ++r) {
    if (s.ring.broken[r]) continue;
    const RingType& t = rn.types[rn.type[r]];
    const int* n = &rn.node[4 * r];
    for (int k = 0; k < 2; ++k) {  // diagonals SW-NE, SE-NW
      const int a = n[k], b = n[k + 2];
      p += axial_damping(s.x[a], s.x[b], s.v[a], s.v[b], t.diagonal.k, beta, s.f[a], s.f[b]);
    }
    // The sides, each at its own stiffness; the perimeter's length L is the sum of the
    // sides, so a taut perimeter adds beta k_p dL/dt along every side.
    Vec3 u[4];
    double rate[4], perimeter_rate = 0;
    for (int k = 0; k < 4; ++k) {
      const int a = n[k], b = n[(k + 1) % 4];
      const Vec3 d = s.x[b] - s.x[a];
      const double l = d.norm();
      u[k] = l > 0 ? Vec3(d / l) : Vec3::Zero();
      rate[k] = (s.v[b] - s.v[a]).dot(u[k]);
      perimeter_rate += rate[k];
    }
    const double kp = s.ring.perimeter[r] > 0 ? t.perimeter.k : 0.0;
    for (int k = 0; k < 4; ++k) {
      const int a = n[k], b = n[(k + 1) % 4];
      const Vec3 f = beta * (t.side.k * rate[k] + kp * perimeter_rate) * u[k];
      s.f[a] += f;
      s.f[b] -= f;
      p += beta * t.side.k * rate[k] * rate[k];
    }
    p += beta * kp * perimeter_rate * perimeter_rate;
  }
  s.energy.damping += p * s.dt;
}

void begin_phase(const Model& /*m*/, State& s, const PhaseSpan& /*p*/) {
  s.ring.peak_phase = 0;
  s.ring.broken_at_phase = s.ring.n_broken;
}

void phase_summary(const Model& m, const State& s, const PhaseSpan& p, nlohmann::json& pj,
                   std::vector<std::string>& warnings) {
  if (m.rings.size() == 0) return;
  const int before = s.ring.broken_at_phase;
  double ult = kInf;
  for (const RingType& rt : m.rings.types) ult = std::min(ult, rt.ultimate_tension);
  pj["ring_peak_tension_N"] = s.ring.peak_phase;
  pj["ring_ultimate_N"] = json_number(ult);
  pj["rings_broken"] = s.ring.n_broken;
  pj["rings_broken_phase"] = s.ring.n_broken - before;
  // The rings this phase tore, in order of rupture (net, row, ring in the row, time):
  // where the net left its range.
  nlohmann::json br = nlohmann::json::array();
  if (s.ring.n_broken > before) {
    std::vector<int> torn;
    for (int r = 0; r < m.rings.size(); ++r)
      if (s.ring.broken[r] && s.ring.broken_t[r] >= p.t_start) torn.push_back(r);
    std::sort(torn.begin(), torn.end(), [&](int a, int b) { return s.ring.broken_t[a] < s.ring.broken_t[b]; });
    for (int r : torn) {
      const RingNetInfo& net = m.rings.nets[m.rings.net[r]];
      const int local = r - net.first_ring;
      br.push_back({{"net", net.name},
                    {"row", local / net.rings_per_row},
                    {"ring", local % net.rings_per_row},
                    {"t_s", s.ring.broken_t[r]},
                    {"peak_N", s.ring.peak[r]}});
    }
    const nlohmann::json& f = br.front();
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "phase '%s': %d ring(s) torn, the first at t = %.4f s (net '%s', row %d, ring %d: "
                  "perimeter tension %.3g N over the ultimate %.3g N)",
                  m.phases[p.index].name.c_str(), s.ring.n_broken - before, f["t_s"].get<double>(),
                  f["net"].get<std::string>().c_str(), f["row"].get<int>(), f["ring"].get<int>(),
                  f["peak_N"].get<double>(), ult);
    warnings.push_back(buf);
  }
  pj["rings_broken_list"] = br;
}

namespace {

// Geometric stiffness bound of the sides: the largest tension over the shortest side.
double side_geo(const RingType& t) {
  return t.ultimate_tension < kInf ? t.ultimate_tension / (t.diameter / kSqrt2) : 0;
}

}  // namespace

void stiffness(const Model& m, const std::vector<double>& inv_mass, std::vector<double>& omega2,
               const State* /*as built*/) {
  const RingNets& rn = m.rings;
  for (int r = 0; r < rn.size(); ++r) {
    const RingType& t = rn.types[rn.type[r]];
    const int* q = &rn.node[4 * r];
    // Sides and diagonals: bars (axial, plus the sides' geometric stiffness).
    for (int k = 0; k < 6; ++k) {
      const double kk = k < 4 ? t.side.k + side_geo(t) : t.diagonal.k;
      const int a = q[kA[k]], c = q[kB[k]];
      const double wi = inv_mass[a], wj = inv_mass[c], cross = std::sqrt(wi * wj);
      omega2[a] += kk * (wi + cross);
      omega2[c] += kk * (wj + cross);
    }
    // Perimeter: K = k g g^T with g_i = d(perimeter)/dx_i, |g_i| <= 2, so the block row of
    // node i is bounded by 4 k (w_i + sum_{j != i} sqrt(w_i w_j)).
    for (int i = 0; i < 4; ++i) {
      const double wi = inv_mass[q[i]];
      double row = wi;
      for (int j = 0; j < 4; ++j)
        if (j != i) row += std::sqrt(wi * inv_mass[q[j]]);
      omega2[q[i]] += 4 * t.perimeter.k * row;
    }
  }
}

std::string stiffest_at(const Model& m, int node) {
  const RingNets& rn = m.rings;
  int best = -1;
  for (int r = 0; r < rn.size() && best < 0; ++r)
    for (int k = 0; k < 4; ++k)
      if (rn.node[4 * r + k] == node) best = r;
  if (best < 0) return "";
  // The same type for every ring at a node of one net: its stiffest linkage.
  const RingNetInfo& net = rn.nets[rn.net[best]];
  const RingType& t = rn.types[rn.type[best]];
  const double ks = t.side.k + side_geo(t), kd = t.diagonal.k, kp = 4 * t.perimeter.k;
  const char* what = "perimeter (4 E A / (pi D))";
  double kk = kp;
  if (ks > kk) {
    what = "side (k + T_ult / side)";
    kk = ks;
  }
  if (kd > kk) {
    what = "diagonal (k)";
    kk = kd;
  }
  const int idx = best - net.first_ring;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s of ring r%d c%d of ring net '%s' (type %s, %.4g N/m)", what,
                idx / net.rings_per_row, idx % net.rings_per_row, net.name.c_str(), t.name.c_str(), kk);
  return buf;
}

}  // namespace ring_net

}  // namespace nf
