// Ring net model (components/ring_net.*): the module generator (layout, names, border
// lists, masses), scene validation and effect bits, and the mechanical response of the
// shipped ring types in displacement-controlled traction:
//  - single ring, 2-point traction (three phases, monotone, transition at (pi/2 - 1) D,
//    rupture when the perimeter reaches T_ult, residual deformation after unloading),
//  - single ring, 4-point traction (transition at (pi/2 - sqrt 2) D, rupture at T_ult),
//  - a 3 x 3 ring panel pulled along and across the rows (different curves),
//  - a load-unload-reload cycle (reload follows the unloading line, then rejoins),
//  - the energy ledger of a dynamic run with plasticity and ruptures,
//  - the stable step bound, and the kernel's cost per ring and step.
//
// Loading method: the pulled nodes are held by anchors (inverse mass 0) and given a
// constant velocity; the step's drift then moves them exactly (the kicks leave an anchored
// node's velocity alone), and the anchor reaction is the force the rig applies. This is a
// rigid, displacement-controlled cross-head as in a test machine, with no extra spring to
// calibrate; the remaining nodes are free and light (a quarter of a ring's wire each), so at
// 0.2 m/s with mild mass-proportional damping the response is quasi-static.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <numbers>
#include <queue>
#include <string>
#include <vector>

#include "components/ring_net.h"
#include "model/builder.h"
#include "model/state.h"
#include "procedures/runner.h"
#include "scene/reader.h"
#include "step/energy.h"
#include "model/stable_dt.h"
#include "step/step.h"

namespace nf {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kSqrt2 = std::numbers::sqrt2;
constexpr double kDt = 1e-5;          // [s] the reference runs' step
constexpr double kSpeed = 0.02;       // [m/s] cross-head speed
constexpr double kPanelSpeed = 0.05;  // [m/s] for the 3 x 3 panel (longer pulls)
constexpr double kDampRate = 500;     // [1/s] mass-proportional (quasi-static pulls)

std::string fmt(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

// A ring net "net" in the xy plane (u = x, v = y), anchors at the named nodes, no gravity,
// one equilibrium phase carrying the damping coefficient.
std::string scene(int rows, int n, const std::string& type, const std::vector<std::string>& anchors,
                  const std::string& extra = "", double damping = kDampRate, double dt = kDt) {
  std::string s = "[solver]\ndt = " + fmt(dt) + "\ngravity = [0.0, 0.0, 0.0]\n\n" + extra;
  s += "\n[[ring_net]]\nname = \"net\"\ntype = \"" + type + "\"\nrows = " + std::to_string(rows) +
       "\nrings_per_row = " + std::to_string(n) +
       "\norigin = [0.0, 0.0, 0.0]\nu = [1.0, 0.0, 0.0]\nv = [0.0, 1.0, 0.0]\n\n";
  for (const std::string& a : anchors) s += "[[anchor]]\npoint = \"" + a + "\"\n\n";
  s += "[[phase]]\nname = \"pull\"\ntype = \"equilibrium\"\nduration = 1.0\ndamping = " + fmt(damping) + "\n";
  return s;
}

Model model_of(const std::string& text) {
  SceneDoc doc = SceneDoc::parse(text, "t.toml");
  return build_model(doc);
}

// Every message of the SceneError a scene raises ("" when it builds).
std::string scene_error(const std::string& text) {
  try {
    model_of(text);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

std::string nn(int i, int j) { return ring_net::node_name("net", i, j); }

// One point of a force-displacement curve.
struct Pt {
  double pull;   // [m] cross-head displacement along the pull direction
  double force;  // [N] total rig force along it
  double perim;  // [N] perimeter linkage tension of ring 0
  double tau;    // [N] ring tension of ring 0
};

// Displacement-controlled rig: the anchors listed as movers travel along dir.
struct Rig {
  Model m;
  State s;
  std::vector<int> movers;  // anchor indices
  Vec3 dir;
  std::vector<Pt> curve;

  Rig(const std::string& text, std::vector<int> mv, const Vec3& d)
      : m(model_of(text)), s(make_state(m)), movers(std::move(mv)), dir(d.normalized()) {
    s.damping = m.has(kDamping) ? m.phases[0].damping : 0;
    compute_forces(m, s);
  }
  double pull() const {
    double p = 0;
    for (int a : movers) p += (s.x[m.anchors.node[a]] - m.nodes.x0[m.anchors.node[a]]).dot(dir);
    return p / movers.size();
  }
  double force() const {
    double f = 0;
    for (int a : movers) f += s.reaction[a].dot(dir);
    return f;
  }
  void speed(double v) {
    for (int a : movers) s.v[m.anchors.node[a]] = v * dir;
  }
  // Steps at cross-head speed v until stop() or max_steps; records every `every` steps.
  void run(double v, const std::function<bool()>& stop, int64_t max_steps = 2000000, int every = 50) {
    speed(v);
    for (int64_t i = 0; i < max_steps; ++i) {
      step(m, s);
      if (i % every == 0) curve.push_back({pull(), force(), s.ring.perimeter[0], s.ring.tension[0]});
      if (stop()) break;
    }
    curve.push_back({pull(), force(), s.ring.perimeter[0], s.ring.tension[0]});
    speed(0);
  }
};

// Force on a recorded curve at pull u (linear interpolation over the loading points).
double force_at(const std::vector<Pt>& c, double u) {
  for (size_t i = 1; i < c.size(); ++i)
    if ((c[i - 1].pull - u) * (c[i].pull - u) <= 0 && c[i].pull != c[i - 1].pull)
      return c[i - 1].force + (c[i].force - c[i - 1].force) * (u - c[i - 1].pull) / (c[i].pull - c[i - 1].pull);
  return NAN;
}

// Largest drop of the force along a curve before index `end` (monotonicity check).
double largest_drop(const std::vector<Pt>& c, size_t end) {
  double fmax = -kInf, drop = 0;
  for (size_t i = 0; i < end && i < c.size(); ++i) {
    fmax = std::max(fmax, c[i].force);
    drop = std::max(drop, fmax - c[i].force);
  }
  return drop;
}

// Largest drop of the force averaged over bins of `bin` [m] of pull, before index `end`:
// the trend of a curve carrying high-frequency noise (a stiff, taut net vibrating).
double binned_drop(const std::vector<Pt>& c, size_t end, double bin) {
  std::vector<double> sum, cnt;
  for (size_t i = 0; i < end && i < c.size(); ++i) {
    const size_t k = static_cast<size_t>(std::max(0.0, c[i].pull) / bin);
    if (k >= sum.size()) sum.resize(k + 1, 0), cnt.resize(k + 1, 0);
    sum[k] += c[i].force;
    cnt[k] += 1;
  }
  double fmax = -kInf, drop = 0;
  for (size_t k = 0; k < sum.size(); ++k)
    if (cnt[k] > 0) {
      fmax = std::max(fmax, sum[k] / cnt[k]);
      drop = std::max(drop, fmax - sum[k] / cnt[k]);
    }
  return drop;
}

void report(const char* what, double measured, double expected, double tol_rel) {
  std::printf("[ring_net] %-46s measured %.6g  expected %.6g  rel.err %+.3e  tol %.2g\n", what, measured, expected,
              expected != 0 ? (measured - expected) / expected : measured, tol_rel);
}

// The result of a monotone traction test up to the first rupture.
struct Traction {
  std::vector<Pt> curve;
  double u_taut = NAN;   // [m] pull at which the perimeter of ring 0 becomes taut
  double f_taut = NAN;   // [N] force then (end of the bending phase)
  double f_rupture = 0;  // [N] largest force before the first rupture
  double u_rupture = 0;  // [m]
  size_t i_rupture = 0;  // index in curve
};

Traction monotone(Rig& rig, double speed = kSpeed) {
  Traction t;
  rig.run(
      speed, [&] { return rig.s.ring.n_broken > 0; }, 4000000, 20);
  t.curve = rig.curve;
  for (size_t i = 0; i < t.curve.size(); ++i) {
    const Pt& p = t.curve[i];
    if (std::isnan(t.u_taut) && p.perim > 0) {
      t.u_taut = p.pull;
      t.f_taut = p.force;
    }
    if (p.force > t.f_rupture) {
      t.f_rupture = p.force;
      t.u_rupture = p.pull;
      t.i_rupture = i;
    }
  }
  return t;
}

const RingType& r275() { return *ring_net::builtin("R275"); }
const RingType& r350() { return *ring_net::builtin("R350"); }

// ---------------------------------------------------------------- generator and scene

TEST(RingNetBuild, ModuleOfBarrierA) {
  // Barrier A module: 16 alternated rows of 12 rings of 275 mm.
  const Model m = model_of(scene(16, 12, "R275", {}));
  const RingNets& rn = m.rings;
  const double D = 0.275, p = D / kSqrt2;
  ASSERT_EQ(rn.size(), 16 * 12);
  ASSERT_EQ(rn.nets.size(), 1u);
  const RingNetInfo& net = rn.nets[0];
  // Each ring has 4 nodes; interior contact points are shared by 2 rings.
  // Nodes: 4 per ring minus one per contact between neighbouring rings; each ring touches
  // 2 rings of the next row except at the ends: (R-1) (2N-1) contacts.
  const int contacts = 15 * (2 * 12 - 1);
  EXPECT_EQ(m.nodes.size(), 4 * 192 - contacts);
  // Sizes: 12 rings span N D sqrt(2) = 4.667 m along u, 16 rows R D/sqrt(2) = 3.111 m across.
  double umax = 0, vmax = 0;
  for (const Vec3& x : m.nodes.x0) {
    umax = std::max(umax, x.x());
    vmax = std::max(vmax, x.y());
  }
  EXPECT_NEAR(umax, 12 * D * kSqrt2, 1e-12);
  EXPECT_NEAR(vmax, 16 * p, 1e-12);
  // Ring (r, c): centre spacing D sqrt(2) in a row, D/sqrt(2) between rows, odd rows
  // shifted by D/sqrt(2); contact points at 45 degrees, radius D/2.
  auto centre = [&](int r, int c) {
    Vec3 s = Vec3::Zero();
    for (int k = 0; k < 4; ++k) s += m.nodes.x0[rn.node[4 * net.ring_at(r, c) + k]];
    return Vec3(s / 4);
  };
  EXPECT_NEAR((centre(4, 7) - centre(4, 6)).norm(), D * kSqrt2, 1e-12);
  EXPECT_NEAR(centre(5, 6).y() - centre(4, 6).y(), p, 1e-12);
  EXPECT_NEAR(centre(5, 6).x() - centre(4, 6).x(), p, 1e-12);
  const int r0 = net.ring_at(4, 6);
  const char* corner[4] = {"SW", "SE", "NE", "NW"};
  const double ang[4] = {225, 315, 45, 135};
  for (int k = 0; k < 4; ++k) {
    const Vec3 d = m.nodes.x0[rn.node[4 * r0 + k]] - centre(4, 6);
    EXPECT_NEAR(d.norm(), D / 2, 1e-12) << corner[k];
    EXPECT_NEAR(std::atan2(d.y(), d.x()) * 180 / kPi, ang[k] > 180 ? ang[k] - 360 : ang[k], 1e-9) << corner[k];
  }
  // Shared contact: NE of (4, 6) is SW of (5, 6); NW of (5, 6) is SE of (6, 6).
  EXPECT_EQ(rn.node[4 * net.ring_at(4, 6) + 2], rn.node[4 * net.ring_at(5, 6) + 0]);
  EXPECT_EQ(rn.node[4 * net.ring_at(5, 6) + 3], rn.node[4 * net.ring_at(6, 6) + 1]);
  // Names: node [i, j] of ring c of row r, SW corner [2c + r%2, r].
  EXPECT_EQ(m.nodes.name[rn.node[4 * net.ring_at(5, 6) + 0]], "net[13,5]");
  EXPECT_EQ(m.nodes.name[rn.node[4 * net.ring_at(5, 6) + 2]], "net[14,6]");
  // One connected graph.
  std::vector<std::vector<int>> adj(m.nodes.size());
  for (int r = 0; r < rn.size(); ++r)
    for (int k = 0; k < 4; ++k) {
      adj[rn.node[4 * r + k]].push_back(rn.node[4 * r + (k + 1) % 4]);
      adj[rn.node[4 * r + (k + 1) % 4]].push_back(rn.node[4 * r + k]);
    }
  std::vector<uint8_t> seen(m.nodes.size(), 0);
  std::queue<int> todo;
  todo.push(0);
  seen[0] = 1;
  int reached = 1;
  while (!todo.empty()) {
    const int i = todo.front();
    todo.pop();
    for (int j : adj[i])
      if (!seen[j]) {
        seen[j] = 1;
        ++reached;
        todo.push(j);
      }
  }
  EXPECT_EQ(reached, m.nodes.size());
  // Border lists: 2N nodes on the bottom and top edges; on the sides, the free nodes of
  // the end rings: 2 per even row on the left (+ the top row's NW), 2 per odd row on the
  // right (+ the bottom row's SE).
  EXPECT_EQ(net.bottom.size(), 24u);
  EXPECT_EQ(net.top.size(), 24u);
  EXPECT_EQ(net.left.size(), 17u);
  EXPECT_EQ(net.right.size(), 17u);
  EXPECT_EQ(m.nodes.name[net.bottom.front()], "net[0,0]");
  EXPECT_EQ(m.nodes.name[net.bottom.back()], "net[23,0]");
  EXPECT_EQ(m.nodes.name[net.top.front()], "net[1,16]");
  EXPECT_EQ(m.nodes.name[net.top.back()], "net[24,16]");
  EXPECT_EQ(m.nodes.name[net.left[2]], "net[0,2]");
  EXPECT_EQ(m.nodes.name[net.left.back()], "net[1,16]");
  EXPECT_EQ(m.nodes.name[net.right.front()], "net[23,0]");
  EXPECT_EQ(m.nodes.name[net.right[1]], "net[24,1]");
  std::vector<int> rings_at(m.nodes.size(), 0);
  for (int q : rn.node) ++rings_at[q];
  for (const auto* list : {&net.bottom, &net.top, &net.left, &net.right}) {
    for (int q : *list) EXPECT_EQ(rings_at[q], 1) << m.nodes.name[q];
    for (size_t k = 1; k < list->size(); ++k) {
      const Vec3 d = m.nodes.x0[(*list)[k]] - m.nodes.x0[(*list)[k - 1]];
      EXPECT_GT(list == &net.bottom || list == &net.top ? d.x() : d.y(), 0);
    }
  }
  int free_nodes = 0;
  for (int c : rings_at) free_nodes += c == 1;
  EXPECT_EQ(free_nodes, 24 + 24 + 17 + 17 - 4);  // 4 corners are in two lists
  // Mass: the wire, density x pi D x bundle area, a quarter per node.
  double mass = 0;
  for (double x : m.nodes.mass) mass += x;
  const double ring_mass = 7850 * kPi * D * 4 * kPi * 0.002 * 0.002 / 4;
  EXPECT_NEAR(r275().mass, ring_mass, 1e-15);
  EXPECT_NEAR(mass, 192 * ring_mass, 1e-12);
  EXPECT_NEAR(m.nodes.mass[net.bottom[0]], ring_mass / 4, 1e-15);
  EXPECT_NEAR(m.nodes.mass[rn.node[4 * net.ring_at(4, 6) + 2]], ring_mass / 2, 1e-15);
  // Rest lengths: sides D/sqrt(2), diagonals D.
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(rn.rest_of(r0, k), k < 4 ? p : D, 1e-12);
  std::printf("[ring_net] barrier A module: %d rings, %d nodes, %.3f x %.3f m, %.2f kg\n", rn.size(), m.nodes.size(),
              umax, vmax, mass);
}

TEST(RingNetBuild, PlacementInAnyPlane) {
  // A net lying in a tilted plane: node [i, j] at origin + (i u + j v) D/sqrt(2).
  const std::string text = R"([solver]
dt = 1e-5
[[ring_net]]
name = "flat"
type = "R350"
rows = 3
rings_per_row = 2
origin = [1.0, 2.0, 3.0]
u = [0.0, 2.0, 0.0]
v = [0.6, 0.0, 0.8]
[[phase]]
name = "p"
duration = 0.1
)";
  const Model m = model_of(text);
  const double p = 0.35 / kSqrt2;
  int found = 0;
  for (int i = 0; i < m.nodes.size(); ++i)
    for (int a = 0; a <= 5; ++a)
      for (int b = 0; b <= 3; ++b)
        if (m.nodes.name[i] == ring_net::node_name("flat", a, b)) {
          const Vec3 want = Vec3(1, 2, 3) + p * a * Vec3(0, 1, 0) + p * b * Vec3(0.6, 0, 0.8);
          EXPECT_NEAR((m.nodes.x0[i] - want).norm(), 0, 1e-12) << m.nodes.name[i];
          ++found;
        }
  EXPECT_EQ(found, m.nodes.size());
  EXPECT_EQ(m.nodes.size(), 4 * 6 - 2 * 3);
  for (int i = 0; i < m.nodes.size(); ++i) EXPECT_EQ(m.nodes.kind[i], NodeKind::kNet);
}

TEST(RingNetBuild, SceneTypesAndErrors) {
  const std::string own = R"(
[[ring_type]]
name = "mine"
diameter = 0.3
windings = 5
wire_diameter = 0.003
ultimate_tension = 40e3
side_yield = 2000.0
perimeter_yield = 35e3
perimeter_hardening = 1e5
)";
  const Model m = model_of(scene(1, 1, "mine", {}, own));
  ASSERT_EQ(m.rings.types.size(), 1u);
  const RingType& t = m.rings.types[0];
  EXPECT_EQ(t.name, "mine");
  EXPECT_EQ(t.side.fy, 2000.0);
  const RingType d = ring_net::derive("x", 0.3, 5, 0.003, 200e9, 7850, 40e3);
  EXPECT_EQ(t.diagonal.fy, d.diagonal.fy);  // not given: the calibration rule
  EXPECT_EQ(t.side.k, d.side.k);
  EXPECT_NEAR(t.perimeter.k, 200e9 * 5 * kPi * 9e-6 / 4 / (kPi * 0.3), 1e-6);
  EXPECT_EQ(t.perimeter.fy, 35e3);
  EXPECT_NEAR(t.perimeter.hp, t.perimeter.k * 1e5 / (t.perimeter.k - 1e5), 1e-6);
  EXPECT_TRUE(m.has(kPlasticity));
  EXPECT_TRUE(m.has(kRupture));

  // No rupture with an infinite ultimate tension; effects can be switched off.
  const std::string unbreakable = R"(
[[ring_type]]
name = "u"
diameter = 0.275
windings = 4
wire_diameter = 0.002
ultimate_tension = inf
)";
  const Model mu = model_of(scene(1, 1, "u", {}, unbreakable));
  EXPECT_TRUE(mu.has(kPlasticity));
  EXPECT_FALSE(mu.has(kRupture));
  const Model moff = model_of(scene(1, 1, "R275", {}, "[effects]\nplasticity = false\nrupture = false\n"));
  EXPECT_FALSE(moff.has(kPlasticity));
  EXPECT_FALSE(moff.has(kRupture));
  // A scene type may restate a shipped one (its values win).
  const Model ms = model_of(scene(1, 1, "R275", {}, R"(
[[ring_type]]
name = "R275"
diameter = 0.275
windings = 4
wire_diameter = 0.002
ultimate_tension = 20e3
)"));
  EXPECT_EQ(ms.rings.types[0].ultimate_tension, 20e3);

  auto has = [](const std::string& msg, const std::string& part) { return msg.find(part) != std::string::npos; };
  std::string e = scene_error(scene(1, 1, "R300", {}));
  EXPECT_TRUE(has(e, "ring_net[0].type: unknown ring type \"R300\" (known: R275, R350)")) << e;
  e = scene_error(scene(1, 1, "mine", {}, own + "side_hardening = 1e12\n"));
  EXPECT_TRUE(has(e, "ring_type[0].side_hardening: expected a post-yield stiffness below")) << e;
  std::string zero = own;
  zero.replace(zero.find("windings = 5"), 12, "windings = 0");
  e = scene_error(scene(1, 1, "mine", {}, zero));
  EXPECT_TRUE(has(e, "ring_type[0].windings")) << e;
  e = scene_error(scene(1, 1, "mine", {}, own + "wire_diameters = 0.003\n"));
  EXPECT_TRUE(has(e, "wire_diameters")) << e;
  e = scene_error(scene(1, 1, "mine", {}, own + own));
  EXPECT_TRUE(has(e, "ring_type name \"mine\" is already used")) << e;
  std::string bad = scene(1, 1, "R275", {});
  bad.replace(bad.find("v = [0.0, 1.0, 0.0]"), 19, "v = [0.5, 1.0, 0.0]");
  e = scene_error(bad);
  EXPECT_TRUE(has(e, "ring_net[0].v: u and v must be perpendicular")) << e;
  bad = scene(1, 1, "R275", {});
  bad.replace(bad.find("u = [1.0, 0.0, 0.0]"), 19, "u = [0.0, 0.0, 0.0]");
  e = scene_error(bad);
  EXPECT_TRUE(has(e, "ring_net[0].u: expected a non-zero direction")) << e;
  e = scene_error(scene(2000, 1000, "R275", {}));
  EXPECT_TRUE(has(e, "net too large")) << e;
  // Two nets with the same name, and a net whose node names clash with a point.
  std::string two = scene(1, 1, "R275", {});
  two += "[[ring_net]]\nname = \"net\"\ntype = \"R275\"\nrows = 1\nrings_per_row = 1\norigin = [5.0, 0.0, 0.0]\n";
  e = scene_error(two);
  EXPECT_TRUE(has(e, "ring_net name \"net\" is already used")) << e;
  e = scene_error(scene(1, 1, "R275", {}, "[[point]]\nname = \"net[1,1]\"\nposition = [9.0, 9.0, 9.0]\nmass = 1.0\n"));
  EXPECT_TRUE(has(e, "a node named \"net[1,1]\" already exists")) << e;
  // Generated nodes can be anchored and named by other components.
  EXPECT_EQ(scene_error(scene(1, 1, "R275", {"net[0,0]", "net[1,1]"})), "");
  e = scene_error(scene(1, 1, "R275", {"net[2,0]"}));
  EXPECT_TRUE(has(e, "unknown point \"net[2,0]\"")) << e;
}

TEST(RingNetBuild, ShippedDefaults) {
  // The documented default sets (docs/models/ring_net.md, "Default ring types and how they were chosen").
  for (const RingType* t : {&r275(), &r350()}) {
    const double D = t->diameter;
    const double area = t->windings * kPi * t->wire_diameter * t->wire_diameter / 4;
    EXPECT_NEAR(t->bundle_area, area, 1e-18);
    EXPECT_NEAR(t->wire_length, kPi * D, 1e-15);
    EXPECT_NEAR(t->perimeter.k, t->wire_youngs * area / (kPi * D), 1e-6);
    EXPECT_EQ(t->perimeter.fy, kInf);
    EXPECT_NEAR(t->mass, 7850 * kPi * D * area, 1e-15);
    // Bending yields sized from the flattening force: sides 40 %, diagonals 10 % of
    // F_flat = 8 % x (d_w/D over R275's) x 2 T_ult; elastic limit at 1 % strain.
    const double f_flat = 0.08 * (t->wire_diameter / D) / (0.002 / 0.275) * 2 * t->ultimate_tension;
    EXPECT_NEAR(t->side.fy, 0.40 * f_flat, 1e-9);
    EXPECT_NEAR(t->diagonal.fy, 0.10 * f_flat, 1e-9);
    EXPECT_NEAR(t->side.fy / t->side.k, 0.01 * D / kSqrt2, 1e-15);
    EXPECT_NEAR(t->diagonal.fy / t->diagonal.k, 0.01 * D, 1e-15);
    std::printf(
        "[ring_net] %s: D %.3f m, %d x %.1f mm wire (A %.2f mm^2, %.0f MPa at T_ult), T_ult %.1f kN, "
        "ring mass %.4f kg\n",
        t->name.c_str(), D, t->windings, 1e3 * t->wire_diameter, 1e6 * t->bundle_area,
        1e-6 * t->ultimate_tension / t->bundle_area, 1e-3 * t->ultimate_tension, t->mass);
    std::printf(
        "[ring_net] %s: perimeter k %.4g N/m; side k %.4g N/m, fy %.1f N, k2 %.4g N/m; diagonal k "
        "%.4g N/m, fy %.1f N, k2 %.4g N/m\n",
        t->name.c_str(), t->perimeter.k, t->side.k, t->side.fy, t->side.k2, t->diagonal.k, t->diagonal.fy,
        t->diagonal.k2);
  }
  EXPECT_EQ(r275().ultimate_tension, 23.3e3);
  EXPECT_EQ(r275().windings, 4);
  EXPECT_EQ(r275().wire_diameter, 0.002);
  EXPECT_EQ(r350().windings, 5);
  EXPECT_EQ(r350().wire_diameter, 0.003);
  // R350: R275's measured ultimate scaled by the bundle area.
  EXPECT_NEAR(r350().ultimate_tension, 23.3e3 * r350().bundle_area / r275().bundle_area, 1e-6);
  EXPECT_EQ(ring_net::builtin("R300"), nullptr);
}

// ---------------------------------------------------------------- single ring

// 2-point traction: SW held, NE pulled along the SW-NE diagonal.
Rig two_point(const std::string& type, const std::string& extra = "") {
  return Rig(scene(1, 1, type, {nn(0, 0), nn(1, 1)}, extra), {1}, Vec3(1, 1, 0));
}

void check_two_point(const RingType& t, const char* label) {
  Rig rig = two_point(t.name);
  const Traction tr = monotone(rig);
  const double D = t.diameter, tu = t.ultimate_tension;
  ASSERT_EQ(rig.s.ring.n_broken, 1) << "the ring must break";
  const std::vector<Pt>& c = tr.curve;
  // Transition: the perimeter becomes taut after a pull of about (pi/2 - 1) D.
  const double u_expected = (kPi / 2 - 1) * D;
  std::printf("[ring_net] %s 2-point: pull at transition %.4f m, force there %.0f N, rupture %.0f N at %.4f m\n", label,
              tr.u_taut, tr.f_taut, tr.f_rupture, tr.u_rupture);
  double w_flat = 0;  // [J] work of the bending phase
  for (size_t i = 1; i < c.size() && c[i].pull <= tr.u_taut; ++i)
    w_flat += 0.5 * (c[i].force + c[i - 1].force) * (c[i].pull - c[i - 1].pull);
  std::printf("[ring_net] %s 2-point: work to flatten %.1f J\n", label, w_flat);
  report("2-point transition pull [m]", tr.u_taut, u_expected, 0.20);
  EXPECT_NEAR(tr.u_taut, u_expected, 0.20 * u_expected);
  // Rupture when the perimeter (the wire) reaches the ultimate tension: its two strands
  // then carry 2 T_ult, on top of what the bending linkages carry in the tensile phase,
  // which is the flattening force (they are yielding, nearly flat): 2 T_ult + F_flat.
  report("2-point rupture force [N]", tr.f_rupture, 2 * tu + tr.f_taut, 0.02);
  EXPECT_NEAR(tr.f_rupture, 2 * tu + tr.f_taut, 0.02 * tr.f_rupture);
  EXPECT_NEAR(rig.s.ring.peak[0], tu, 0.01 * tu);
  // The flattening force is a small share of the rupture force.
  const double share = tr.f_taut / tr.f_rupture;
  std::printf("[ring_net] %s 2-point: flattening force / rupture force = %.3f (5 %% .. 15 %%)\n", label, share);
  EXPECT_GT(share, 0.05);
  EXPECT_LT(share, 0.15);
  // Three phases: soft (secant stiffness over 20..80 % of the transition pull), then stiff
  // (secant between 30 % and 80 % of the rupture force), at least 100 times stiffer.
  const double k_soft = (force_at(c, 0.8 * tr.u_taut) - force_at(c, 0.2 * tr.u_taut)) / (0.6 * tr.u_taut);
  double u30 = NAN, u80 = NAN;
  for (size_t i = 0; i < tr.i_rupture; ++i) {
    if (std::isnan(u30) && c[i].force >= 0.3 * tr.f_rupture) u30 = c[i].pull;
    if (std::isnan(u80) && c[i].force >= 0.8 * tr.f_rupture) u80 = c[i].pull;
  }
  const double k_stiff = 0.5 * tr.f_rupture / (u80 - u30);
  std::printf(
      "[ring_net] %s 2-point: soft stiffness %.4g N/m, stiff %.4g N/m (ratio %.0f), "
      "4 E A / (pi D) = %.4g N/m\n",
      label, k_soft, k_stiff, k_stiff / k_soft, 4 * t.perimeter.k);
  EXPECT_GT(k_soft, 0);
  EXPECT_GT(k_stiff / k_soft, 100);
  // The tensile phase is the wire bundle: 2 strands of a loop of stiffness E A / (pi D),
  // pulled at one point, give 4 E A / (pi D) (less a little for the bending linkages'
  // elastic share of the pull and the strands' residual angle).
  EXPECT_NEAR(k_stiff, 4 * t.perimeter.k, 0.25 * 4 * t.perimeter.k);
  // In the tensile phase the pulling force is about twice the ring tension.
  for (const Pt& p : c)
    if (p.force > 0.5 * tr.f_rupture && p.force < 0.95 * tr.f_rupture) {
      EXPECT_NEAR(p.force, 2 * p.tau, 0.03 * p.force) << "at pull " << p.pull;
    }
  // Monotone up to rupture (the largest drop of the force is below 0.2 % of its peak).
  const double drop = largest_drop(c, tr.i_rupture + 1);
  std::printf("[ring_net] %s 2-point: largest force drop before rupture %.3g N\n", label, drop);
  EXPECT_LT(drop, 2e-3 * tr.f_rupture);
  // After rupture the ring carries nothing.
  EXPECT_EQ(rig.s.ring.broken[0], 1);
  step(rig.m, rig.s);
  EXPECT_NEAR(rig.force(), 0, 1e-9);
  EXPECT_NEAR(rig.s.ring.peak_all, tu, 0.01 * tu);
  EXPECT_EQ(rig.s.ring.peak_ring, 0);
}

TEST(RingNetSingle, TwoPointTractionR275) { check_two_point(r275(), "R275"); }
TEST(RingNetSingle, TwoPointTractionR350) { check_two_point(r350(), "R350"); }

TEST(RingNetSingle, TwoPointResidualDeformation) {
  // Pull into the tensile phase (force 50 % of 2 T_ult), unload to zero force.
  const double tu = r275().ultimate_tension, D = 0.275;
  Rig rig = two_point("R275");
  rig.run(kSpeed, [&] { return rig.force() > tu; });
  const double u_max = rig.pull();
  rig.run(-kSpeed, [&] { return rig.force() <= 0; });
  const double u_res = rig.pull();
  std::printf("[ring_net] R275 2-point unloaded from %.0f N at %.4f m: residual pull %.4f m (%.1f %%)\n", tu, u_max,
              u_res, 100 * u_res / u_max);
  // Nearly all of the flattening stays: the ring keeps its doubled-strand shape.
  EXPECT_GT(u_res, 0.9 * (kPi / 2 - 1) * D);
  EXPECT_GT(u_res / u_max, 0.95);
  EXPECT_EQ(rig.s.ring.perimeter[0], 0);  // slack again
  double ep = 0;
  for (int k = 0; k < 6; ++k) ep += std::abs(rig.s.ring.plastic_of(0, k));
  EXPECT_GT(ep, 0.1 * D);
  EXPECT_GT(rig.s.energy.net_plastic, 0);

  // Without plasticity the same cycle comes back to the initial shape.
  Rig el = two_point("R275", "[effects]\nplasticity = false\n");
  el.run(kSpeed, [&] { return el.force() > tu; });
  el.run(-kSpeed, [&] { return el.force() <= 0; });
  std::printf("[ring_net] elastic ring (plasticity off): residual pull %.2e m\n", el.pull());
  EXPECT_LT(std::abs(el.pull()), 1e-3 * D);
  EXPECT_EQ(el.s.energy.net_plastic, 0);
}

TEST(RingNetSingle, RuptureSwitchedOff) {
  // [effects] rupture = false: the ring holds past its ultimate tension; the peak is kept.
  const double tu = r275().ultimate_tension;
  Rig rig = two_point("R275", "[effects]\nrupture = false\n");
  ASSERT_FALSE(rig.m.has(kRupture));
  rig.run(kSpeed, [&] { return rig.force() > 3 * tu; });
  EXPECT_EQ(rig.s.ring.n_broken, 0);
  EXPECT_GT(rig.s.ring.peak_all, 1.4 * tu);
  EXPECT_EQ(rig.s.ring.peak[0], rig.s.ring.peak_all);
  EXPECT_NEAR(rig.force(), 2 * rig.s.ring.tension[0], 0.03 * rig.force());
}

TEST(RingNetSingle, FourPointTraction) {
  // SW and SE held, NW and NE pulled together across the ring (+v): the ring is stretched
  // into a rectangle of fixed width D/sqrt(2), which reaches the wire length when its
  // height is pi D/2 - D/sqrt(2): a pull of (pi/2 - sqrt 2) D. Two strands then carry
  // the load: rupture when the perimeter reaches T_ult, at 2 T_ult + the bending share.
  const RingType& t = r275();
  const double D = t.diameter, tu = t.ultimate_tension;
  Rig rig(scene(1, 1, "R275", {nn(0, 0), nn(1, 0), nn(0, 1), nn(1, 1)}), {2, 3}, Vec3(0, 1, 0));
  const Traction tr = monotone(rig);
  ASSERT_EQ(rig.s.ring.n_broken, 1);
  const double u_expected = (kPi / 2 - kSqrt2) * D;
  std::printf("[ring_net] R275 4-point: transition %.4f m, force there %.0f N, rupture %.0f N\n", tr.u_taut, tr.f_taut,
              tr.f_rupture);
  report("4-point transition pull [m]", tr.u_taut, u_expected, 0.20);
  EXPECT_NEAR(tr.u_taut, u_expected, 0.20 * u_expected);
  report("4-point rupture force [N]", tr.f_rupture, 2 * tu + tr.f_taut, 0.02);
  EXPECT_NEAR(tr.f_rupture, 2 * tu + tr.f_taut, 0.02 * tr.f_rupture);
  EXPECT_NEAR(rig.s.ring.peak[0], tu, 0.01 * tu);
  EXPECT_LT(largest_drop(tr.curve, tr.i_rupture + 1), 2e-3 * tr.f_rupture);
  EXPECT_LT(tr.f_taut / tr.f_rupture, 0.15);
  // The 4-point transition comes much earlier than the 2-point one.
  Rig two = two_point("R275");
  const Traction t2 = monotone(two);
  EXPECT_LT(tr.u_taut, 0.5 * t2.u_taut);
}

TEST(RingNetSingle, SidesCappedInCompression) {
  // SW and NW held, SE and NE pushed towards them along the rows by 4 mm (every node
  // prescribed): the two sides along the rows shorten by exactly 4 mm, the sides across
  // keep their length. side_compression_yield caps the sides in compression only: the rig
  // force falls by twice the bilinear law's drop, 2 [(fy - fyc) + k2 (fyc - fy) / k], and
  // pulling the same way shows no change.
  const RingType& t = r275();
  const double fy = t.side.fy, fyc = 0.25 * fy, k = t.side.k, k2 = t.side.k2, push = 0.004;
  const std::string capped =
      "[[ring_type]]\nname = \"RC\"\ndiameter = 0.275\nwindings = 4\n"
      "wire_diameter = 0.002\nultimate_tension = 23.3e3\nside_compression_yield = " +
      fmt(fyc) + "\n";
  const std::string plain =
      "[[ring_type]]\nname = \"RC\"\ndiameter = 0.275\nwindings = 4\n"
      "wire_diameter = 0.002\nultimate_tension = 23.3e3\n";
  const auto rig_force = [&](const std::string& type, double sign) {
    Rig rig(scene(1, 1, "RC", {nn(0, 0), nn(1, 0), nn(0, 1), nn(1, 1)}, type), {1, 3}, Vec3(sign, 0, 0));
    const double v = 0.01;  // [m/s]
    rig.run(
        v, [&] { return rig.pull() >= push - 0.5 * v * kDt; }, 1000000, 1000);
    compute_forces(rig.m, rig.s);
    return rig.force();
  };
  const double f_plain = rig_force(plain, -1), f_capped = rig_force(capped, -1);
  const double drop = 2 * ((fy - fyc) + k2 * (fyc - fy) / k);
  std::printf(
      "[ring_net] R275 sides pushed 4 mm: %.1f N, capped at %.0f N in compression: %.1f N (drop %.1f, expected %.1f)\n",
      f_plain, fyc, f_capped, f_plain - f_capped, drop);
  EXPECT_NEAR(f_plain - f_capped, drop, 0.01 * drop);
  EXPECT_NEAR(rig_force(plain, 1), rig_force(capped, 1), 1e-9 * std::abs(rig_force(plain, 1)));
  // Not given, the compression yield is the tension yield (the shipped types are symmetric).
  EXPECT_EQ(t.side.fyc, t.side.fy);
  EXPECT_EQ(t.diagonal.fyc, t.diagonal.fy);
}

TEST(RingNetSingle, LoadUnloadReload) {
  // Pull into the bending phase (0.10 m, past yield, before the transition), unload to zero
  // force, reload into the tensile phase. The reload retraces the unloading line (elastic)
  // and rejoins the monotone curve past the earlier maximum.
  Rig mono = two_point("R275");
  mono.run(kSpeed, [&] { return mono.pull() > 0.16; });
  Rig rig = two_point("R275");
  rig.run(kSpeed, [&] { return rig.pull() >= 0.10; });
  const size_t i_unload = rig.curve.size();
  const double u_max = rig.pull(), f_max = rig.force();
  rig.run(-kSpeed, [&] { return rig.force() <= 0; });
  const size_t i_reload = rig.curve.size();
  const double u_res = rig.pull();
  rig.run(kSpeed, [&] { return rig.pull() > 0.16; });
  std::vector<Pt> unload(rig.curve.begin() + i_unload, rig.curve.begin() + i_reload);
  std::vector<Pt> reload(rig.curve.begin() + i_reload, rig.curve.end());
  std::reverse(unload.begin(), unload.end());  // by increasing pull
  std::printf("[ring_net] cycle: unloaded from %.0f N at %.4f m to 0 at %.4f m\n", f_max, u_max, u_res);
  EXPECT_GT(u_res, 0.8 * u_max);  // mostly plastic
  EXPECT_LT(u_res, u_max - 1e-4);
  // Reload on the unloading line (within 2 % of the force at the turning point).
  double worst = 0;
  for (int k = 1; k < 10; ++k) {
    const double u = u_res + (u_max - u_res) * k / 10.0;
    worst = std::max(worst, std::abs(force_at(reload, u) - force_at(unload, u)));
  }
  std::printf("[ring_net] cycle: reload vs unload line, largest gap %.1f N (%.2f %% of %.0f N)\n", worst,
              100 * worst / f_max, f_max);
  EXPECT_LT(worst, 0.02 * f_max);
  // Rejoins the monotone curve: from 10 mm past the turning point on, within 2 %.
  double worst_join = 0;
  for (double u = u_max + 0.01; u < 0.15; u += 0.005)
    worst_join = std::max(worst_join, std::abs(force_at(reload, u) / force_at(mono.curve, u) - 1));
  std::printf("[ring_net] cycle: reload vs monotone curve past the turning point, largest gap %.2f %%\n",
              100 * worst_join);
  EXPECT_LT(worst_join, 0.02);
  // Into the tensile phase, the two coincide too.
  const double f16 = force_at(mono.curve, 0.158), r16 = force_at(reload, 0.158);
  std::printf("[ring_net] cycle: at 0.158 m monotone %.0f N, reloaded %.0f N\n", f16, r16);
  EXPECT_NEAR(r16, f16, 0.03 * f16);
}

// ---------------------------------------------------------------- 3 x 3 panel

struct PanelCurve {
  Traction t;
  int n_movers = 0;
};

PanelCurve panel(bool along) {
  // Along the rows: left border held, right border pulled along u. Across: bottom border
  // held, top border pulled along v.
  const Model probe = model_of(scene(3, 3, "R275", {}));
  const RingNetInfo& net = probe.rings.nets[0];
  const std::vector<int>& held = along ? net.left : net.bottom;
  const std::vector<int>& moved = along ? net.right : net.top;
  std::vector<std::string> anchors;
  for (int q : held) anchors.push_back(probe.nodes.name[q]);
  std::vector<int> movers;
  for (int q : moved) {
    movers.push_back(static_cast<int>(anchors.size()));
    anchors.push_back(probe.nodes.name[q]);
  }
  Rig rig(scene(3, 3, "R275", anchors), movers, along ? Vec3(1, 0, 0) : Vec3(0, 1, 0));
  PanelCurve pc;
  pc.t = monotone(rig, kPanelSpeed);
  pc.n_movers = static_cast<int>(movers.size());
  return pc;
}

TEST(RingNetPanel, AlongAndAcrossDiffer) {
  const PanelCurve a = panel(true), c = panel(false);
  const double tu = r275().ultimate_tension;
  std::printf("[ring_net] 3x3 panel along: %d pulled nodes, first rupture at %.0f N, %.4f m\n", a.n_movers,
              a.t.f_rupture, a.t.u_rupture);
  std::printf("[ring_net] 3x3 panel across: %d pulled nodes, first rupture at %.0f N, %.4f m\n", c.n_movers,
              c.t.f_rupture, c.t.u_rupture);
  for (double u : {0.02, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3})
    std::printf("[ring_net]   pull %.3f m: along %8.0f N, across %8.0f N\n", u, force_at(a.t.curve, u),
                force_at(c.t.curve, u));
  // Along the rows, every cut across the panel through a middle-row ring crosses that ring
  // alone: the panel is at most as strong as one ring pulled by its two strands at T_ult
  // (less when they share the load unevenly) plus what the bending linkages carry, the
  // soft phase's force (taken at 0.3 m, late in it).
  const double f_soft = force_at(a.t.curve, 0.3);
  report("3x3 along: first rupture force [N]", a.t.f_rupture, 2 * tu + f_soft, 0.15);
  EXPECT_GT(a.t.f_rupture, 0.85 * 2 * tu);
  EXPECT_LT(a.t.f_rupture, 1.05 * (2 * tu + f_soft));
  EXPECT_GT(c.t.f_rupture, 4 * tu);
  EXPECT_LT(c.t.f_rupture, 6 * tu * 1.05);
  // The curves differ: the rupture force, the pull at rupture and the force at equal pull
  // (along the rows the rings first turn about their contact points: a long soft phase).
  EXPECT_GT(c.t.f_rupture / a.t.f_rupture, 1.5);
  EXPECT_GT(a.t.u_rupture / c.t.u_rupture, 2.0);
  for (double u : {0.05, 0.1, 0.2}) EXPECT_GT(force_at(c.t.curve, u), 2 * force_at(a.t.curve, u)) << u;
  // Both rise monotonically (trend over 5 mm bins, within 1 % of the peak).
  const double da = binned_drop(a.t.curve, a.t.i_rupture + 1, 0.005);
  const double dc = binned_drop(c.t.curve, c.t.i_rupture + 1, 0.005);
  std::printf("[ring_net] 3x3 panel: largest drop of the 5 mm trend: along %.0f N, across %.0f N\n", da, dc);
  EXPECT_LT(da, 0.01 * a.t.f_rupture);
  EXPECT_LT(dc, 0.01 * c.t.f_rupture);
}

// ---------------------------------------------------------------- energy, stability, cost

// An n x n R275 panel hanging in the xz plane from its top border, with gravity.
Model hanging_panel(int n, double dt) {
  std::string text = "[solver]\ndt = " + fmt(dt) + R"(
gravity = [0.0, 0.0, -9.81]
[[ring_net]]
name = "net"
type = "R275"
rows = )" + std::to_string(n) +
                     "\nrings_per_row = " + std::to_string(n) + R"(
origin = [0.0, 0.0, 0.0]
u = [1.0, 0.0, 0.0]
v = [0.0, 0.0, 1.0]
)";
  const Model probe = model_of(text + "[[phase]]\nname = \"p\"\nduration = 1.0\n");
  for (int q : probe.rings.nets[0].top) text += "[[anchor]]\npoint = \"" + probe.nodes.name[q] + "\"\n";
  return model_of(text + "[[phase]]\nname = \"p\"\nduration = 1.0\n");
}

// Its state with every free node thrown down at 100 m/s, forces evaluated.
State thrown_down(const Model& m) {
  State s = make_state(m);
  for (int i = 0; i < m.nodes.size(); ++i)
    if (s.inv_mass[i] > 0) s.v[i] = Vec3(0, 0, -100);
  compute_forces(m, s);
  return s;
}

// A 4 x 4 panel thrown down at 100 m/s (6 kJ): the rings flatten (plastic work), tighten
// and some break (their elastic energy is released into net_plastic). Returns the ledger's
// largest |E(t) - E(0)| over the largest energy in play (as the runner's
// balance_error_rel), over 40 ms.
double dynamic_panel_balance(double dt, State* out = nullptr) {
  const Model m = hanging_panel(4, dt);
  EXPECT_TRUE(m.has(kPlasticity) && m.has(kRupture) && m.has(kGravity));
  State s = thrown_down(m);
  sample_energy(m, s);
  const double e0 = s.energy.total(), grav0 = s.energy.gravitational, kin0 = s.energy.kinetic;
  double scale = 0, err = 0;
  const int n = static_cast<int>(std::lround(0.04 / dt));
  for (int k = 0; k < n; ++k) {
    step(m, s);
    sample_energy(m, s);
    const Ledger& L = s.energy;
    scale = std::max(scale, L.kinetic + L.elastic + L.dissipated() + std::abs(L.gravitational - grav0));
    err = std::max(err, std::abs(L.total() - e0));
  }
  const Ledger& L = s.energy;
  std::printf(
      "[ring_net] dynamic panel, dt %.0e s: kinetic %.1f -> %.1f J, elastic %.1f J, net_plastic %.1f J, "
      "gravity %.1f J, %d rings broken, peak ring tension %.0f N; balance error %.3g %%\n",
      dt, kin0, L.kinetic, L.elastic, L.net_plastic, L.gravitational - grav0, s.ring.n_broken, s.ring.peak_all,
      100 * err / scale);
  if (out) *out = s;
  return err / scale;
}

TEST(RingNetDynamics, EnergyBalanceWithPlasticityAndRupture) {
  State s;
  const double fine = dynamic_panel_balance(2e-6, &s);
  EXPECT_GT(s.ring.n_broken, 0);
  EXPECT_GT(s.energy.net_plastic, 0.5 * 5965);
  EXPECT_NEAR(s.ring.peak_all, r275().ultimate_tension, 0.05 * r275().ultimate_tension);
  for (int r = 0; r < 16; ++r) {
    if (s.ring.broken[r])
      EXPECT_LT(s.ring.broken_t[r], 0.04);
    else
      EXPECT_EQ(s.ring.broken_t[r], kInf);
  }
  EXPECT_LT(fine, 5e-3);
  // At the reference step too.
  EXPECT_LT(dynamic_panel_balance(1e-5), 5e-3);
}

// The same bits, double by double (a NaN equals itself here; -0 differs from +0).
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

TEST(RingNetDynamics, LanesMatchRingByRing) {
  // forces() takes rings 8 at a time in AVX-512 lanes, or 4 in AVX lanes (where the CPU
  // has them); each must give the ring-by-ring result bit for bit, through yielding,
  // rupture and the groups that fall back (a broken ring, the rings left at the end). A
  // 5 x 5 panel (25 rings) thrown down at 100 m/s from its top border, every step
  // compared over 40 ms.
  const Model m = hanging_panel(5, 1e-5);
  ASSERT_EQ(m.rings.size(), 25);
  State s = thrown_down(m);
  auto same = [](const State& a, const State& b) {
    return same_bits(a.f, b.f) && same_bits(a.ring.plastic, b.ring.plastic) &&
           same_bits(a.ring.perimeter, b.ring.perimeter) && same_bits(a.ring.tension, b.ring.tension) &&
           same_bits(a.ring.peak, b.ring.peak) && same_bits(a.ring.broken, b.ring.broken) &&
           same_bits(a.ring.broken_t, b.ring.broken_t) && a.ring.n_broken == b.ring.n_broken &&
           a.ring.peak_ring == b.ring.peak_ring && a.ring.peak_all == b.ring.peak_all &&
           a.ring.peak_phase == b.ring.peak_phase &&
           std::memcmp(&a.energy.net_plastic, &b.energy.net_plastic, sizeof(double)) == 0;
  };
  int yield_steps = 0, mismatches = 0, widths[9] = {};
  for (int k = 0; k < 4000; ++k) {
    State a = s, b = s, c = s;
    for (State* x : {&a, &b, &c}) std::fill(x->f.begin(), x->f.end(), Vec3(1, -2, 3));
    ++widths[ring_net::forces_lanes(m, a, 4)];
    ++widths[ring_net::forces_lanes(m, c, 8)];
    EXPECT_EQ(ring_net::forces_lanes(m, b, 1), 1);
    if (!(same(a, b) && same(c, b)) && ++mismatches < 4) ADD_FAILURE() << "lanes and ring by ring differ at step " << k;
    yield_steps += !same_bits(a.ring.plastic, s.ring.plastic);
    step(m, s);
  }
  std::printf(
      "[ring_net] lanes vs ring by ring: 4000 steps, %d with yielding, %d rings broken, %d mismatches "
      "(8 lanes used %d times, 4 lanes %d, ring by ring %d)\n",
      yield_steps, s.ring.n_broken, mismatches, widths[8], widths[4], widths[1]);
  if (widths[4] == 0) GTEST_SKIP() << "no AVX on this CPU: only ring by ring runs here";
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(yield_steps, 100);    // the yielding lanes were exercised
  EXPECT_GT(s.ring.n_broken, 0);  // and groups with a broken ring
}

TEST(RingNetDynamics, StableStepBound) {
  // The Gershgorin bound on the taut ring must not be optimistic: a run at 95 % of the
  // estimated critical step stays bounded through the tensile phase.
  const Model m0 = model_of(scene(1, 1, "R275", {nn(0, 0), nn(1, 1)}));
  const StableStep st = estimate_stable_step(m0);
  std::printf("[ring_net] R275 single ring: dt_critical %.3g s (%s)\n", st.dt_critical, st.element.c_str());
  EXPECT_GT(st.dt_critical, 1e-5);  // the reference step works
  EXPECT_NE(st.element.find("perimeter (4 E A / (pi D)) of ring r0 c0 of ring net 'net'"), std::string::npos)
      << st.element;
  const Model m16 = model_of(scene(16, 12, "R275", {}));
  const StableStep s16 = estimate_stable_step(m16);
  std::printf("[ring_net] R275 module: dt_critical %.3g s\n", s16.dt_critical);
  EXPECT_GT(s16.dt_critical, 1e-5);
  std::string text = scene(1, 1, "R275", {nn(0, 0), nn(1, 1)}, "", 0, 0.95 * st.dt_critical);
  text.replace(text.find("[solver]\n"), 9, "[solver]\nallow_dt_above_critical = true\n");
  Rig rig(text, {1}, Vec3(1, 1, 0));
  rig.run(2.0, [&] { return rig.force() > 1.8 * r275().ultimate_tension || !rig.s.x[2].allFinite(); });
  EXPECT_TRUE(rig.s.x[2].allFinite());
  EXPECT_LT(rig.force(), 3 * r275().ultimate_tension);
}

TEST(RingNetDynamics, CostPerRingStep) {
  // Barrier A module (192 rings), top border held, gravity: time the ring kernel alone and
  // the whole step.
  std::string text = R"([solver]
dt = 1e-5
[[ring_net]]
name = "net"
type = "R275"
rows = 16
rings_per_row = 12
origin = [0.0, 0.0, 0.0]
u = [1.0, 0.0, 0.0]
v = [0.0, 0.0, 1.0]
[[phase]]
name = "p"
duration = 1.0
)";
  const Model probe = model_of(text);
  for (int q : probe.rings.nets[0].top) text += "[[anchor]]\npoint = \"" + probe.nodes.name[q] + "\"\n";
  const Model m = model_of(text);
  State s = make_state(m);
  compute_forces(m, s);
  for (int k = 0; k < 2000; ++k) step(m, s);  // let it sag into a deformed state
  const int reps = 20000;
  using Clock = std::chrono::steady_clock;
  auto t0 = Clock::now();
  for (int k = 0; k < reps; ++k) ring_net::forces(m, s);
  const double kernel = std::chrono::duration<double>(Clock::now() - t0).count();
  t0 = Clock::now();
  for (int k = 0; k < reps; ++k) step(m, s);
  const double whole = std::chrono::duration<double>(Clock::now() - t0).count();
  const double per_kernel = 1e9 * kernel / (reps * double(m.rings.size()));
  const double per_step = 1e9 * whole / (reps * double(m.rings.size()));
  std::printf(
      "[ring_net] cost: ring kernel %.1f ns per ring-step, whole step %.1f ns per ring-step "
      "(%d rings, %d nodes)\n",
      per_kernel, per_step, m.rings.size(), m.nodes.size());
  EXPECT_TRUE(s.x[0].allFinite());
  EXPECT_LT(per_kernel, 2000);  // generous: shared CI machines
}

// ---------------------------------------------------------------- template scenes

TEST(RingNetTemplates, ShippedScenesRun) {
  auto load = [](const char* name) {
    SceneDoc doc = SceneDoc::load(std::string(NETFALL_SOURCE_DIR) + "/templates/scenes/" + name);
    return build_model(doc);
  };
  // 2-point traction by a hanging 2000 kg load: at rest in the tensile phase, ring tension
  // m g / 2, flattened to about pi D / 2 between the pulled points.
  {
    const Model m = load("ring_two_point.toml");
    const RunResult r = run(m, RunOptions{});
    ASSERT_TRUE(r.completed) << r.message;
    const State& s = r.state;
    const double mg = 2000 * 9.81, D = 0.275;
    const double span = (s.x[m.rings.node[2]] - s.x[m.rings.node[0]]).norm();
    std::printf(
        "[ring_net] ring_two_point.toml: ring tension %.0f N (m g / 2 = %.0f N), SW-NE %.4f m "
        "(pi D / 2 = %.4f m), net_plastic %.1f J, balance error %.2g\n",
        s.ring.tension[0], mg / 2, span, kPi * D / 2, s.energy.net_plastic,
        r.summary["energy"]["balance_error_rel"].get<double>());
    EXPECT_NEAR(s.ring.tension[0], mg / 2, 0.03 * mg / 2);
    EXPECT_NEAR(span, kPi * D / 2, 0.03 * kPi * D / 2);
    EXPECT_EQ(s.ring.n_broken, 0);
    // summary.json's per-phase peak is the kernel's every-step peak, not a frame sample.
    double peak = 0;
    for (const auto& ph : r.summary["phases"]) peak = std::max(peak, ph["ring_peak_tension_N"].get<double>());
    EXPECT_EQ(peak, s.ring.peak_all);
    EXPECT_GT(s.energy.net_plastic, 0);
  }
  // 3 x 3 panel under a 1500 kg load: at rest, intact, the top border carrying the weight.
  {
    const Model m = load("ring_panel.toml");
    const RunResult r = run(m, RunOptions{});
    ASSERT_TRUE(r.completed) << r.message;
    const State& s = r.state;
    double up = 0, weight = 0;
    for (int a = 0; a < m.anchors.size(); ++a) up += s.reaction[a].z();
    for (double x : m.nodes.mass) weight += x * 9.81;
    std::printf(
        "[ring_net] ring_panel.toml: anchors carry %.0f N of %.0f N, peak ring tension %.0f N, "
        "net_plastic %.1f J, balance error %.2g\n",
        up, weight, s.ring.peak_all, s.energy.net_plastic, r.summary["energy"]["balance_error_rel"].get<double>());
    EXPECT_NEAR(up, weight, 0.01 * weight);
    EXPECT_EQ(s.ring.n_broken, 0);
    EXPECT_GT(s.energy.net_plastic, 0);
  }
}

}  // namespace
}  // namespace nf
